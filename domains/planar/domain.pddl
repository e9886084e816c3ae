; The planar world: a 2-link arm fixed at the origin of a table seen from above, flat discs
; on the table, rectangular regions and tall round pillars. The arm (and a carried disc) must
; miss the pillars; a carried disc passes over the discs lying on the table; a placed disc must
; lie inside its region and overlap no disc already there.
;
; Continuous parameters (dimensions in brackets):
;   conf  [2]  joint angles of the arm (rad)
;   pose  [2]  centre of a disc on the table (m)
;   grasp [2]  where the disc centre sits relative to the gripper, in the table frame (m)
;   traj  [6]  three joint-space via points between a motion's start and end configurations,
;              as offsets (rad) from the straight joint-space line between them
(define (domain planar)
  (:requirements :strips :typing)
  (:types disc region - object)
  (:continuous-types (conf 2) (pose 2) (grasp 2) (traj 6))
  (:predicates
    (arm-at ?q - conf)
    (at ?d - disc ?p - pose)
    (holding ?d - disc ?g - grasp)
    (handempty)
    (in ?d - disc ?r - region))

  (:action pick
    :parameters (?d - disc ?p - pose ?g - grasp ?q0 - conf ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q)
                      (CFree ?q0 ?t ?q)
                      (GraspH ?d ?g)
                      (Kin ?d ?q ?p ?g))
    :precondition (and (arm-at ?q0) (at ?d ?p) (handempty))
    :effect (and (holding ?d ?g) (arm-at ?q)
                 (not (arm-at ?q0)) (not (at ?d ?p)) (not (handempty))))

  (:action place
    :parameters (?d - disc ?r - region ?p - pose ?g - grasp ?q0 - conf ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q)
                      (CFreeH ?d ?g ?q0 ?t ?q)
                      (Kin ?d ?q ?p ?g)
                      (Stable ?d ?p ?r)
                      (forall (?o - disc ?po - pose)
                        (imply (at ?o ?po) (NoOverlap ?d ?p ?o ?po))))
    :precondition (and (arm-at ?q0) (holding ?d ?g))
    :effect (and (at ?d ?p) (in ?d ?r) (handempty) (arm-at ?q)
                 (not (arm-at ?q0)) (not (holding ?d ?g))))
)
