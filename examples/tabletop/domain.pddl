; The tabletop world, seen from the side: x runs along the table, z up, the table's top at
; z = 0. A two-joint arm on a post picks a block with a suction cup on its top face and puts
; it down inside a region; the arm's links, and the block it carries, must miss the obstacles
; standing on the table (a wall between the block and the region).
;
; Continuous parameters (dimensions in brackets):
;   conf  [2]  the arm's joint angles (rad)
;   pose  [1]  where a block stands on the table: its centre's x (m)
;   grasp [1]  where the cup holds the block: the cup's x minus the block's centre's (m)
;   traj  [6]  three joint-space via points between a motion's start and end configurations,
;              as offsets (rad) from the straight joint-space line between them
(define (domain tabletop)
  (:requirements :strips :typing)
  (:types block region - object)
  (:continuous-types (conf 2) (pose 1) (grasp 1) (traj 6))
  (:predicates
    (arm-at ?q - conf)
    (at ?b - block ?p - pose)
    (holding ?b - block ?g - grasp)
    (handempty)
    (in ?b - block ?r - region))

  (:action pick
    :parameters (?b - block ?p - pose ?g - grasp ?q0 - conf ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q)
                      (CFree ?q0 ?t ?q)
                      (TopGrasp ?b ?g)
                      (Kin ?b ?q ?p ?g))
    :precondition (and (arm-at ?q0) (at ?b ?p) (handempty))
    :effect (and (holding ?b ?g) (arm-at ?q)
                 (not (arm-at ?q0)) (not (at ?b ?p)) (not (handempty))))

  (:action place
    :parameters (?b - block ?r - region ?p - pose ?g - grasp ?q0 - conf ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q)
                      (CFreeH ?b ?g ?q0 ?t ?q)
                      (Kin ?b ?q ?p ?g)
                      (Inside ?b ?p ?r))
    :precondition (and (arm-at ?q0) (holding ?b ?g))
    :effect (and (at ?b ?p) (in ?b ?r) (handempty) (arm-at ?q)
                 (not (arm-at ?q0)) (not (holding ?b ?g))))
)
