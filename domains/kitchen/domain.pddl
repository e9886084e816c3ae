; The kitchen (paper Fig. 5, §V-A): a Franka Panda on a mobile base fetches a pear from one of
; three drawers of a grocery cabinet, washes it in the sink, cooks it in the saucepan with
; water it fetches in a cup, and serves it from a tray onto a plate. The base stands at one station per area (start, cabinet, sink, stove, dining);
; every arm motion has its configurations, trajectory and the constraints that make it
; executable. Geometry and constraint functions: shycobra_cli/worlds/kitchen.
;
; Continuous parameters (dimensions in brackets):
;   conf  [7]   Panda arm joint angles (rad), relative to the base at its station
;   pose  [4]   bottom centre of an object (m, world frame) and its yaw about the vertical (rad)
;   grasp [2]   the direction the hand comes from about the object's axis (rad, object frame)
;               and the height above the object's bottom where the fingers close (m); the
;               family (top or side) is the object's: pear top, cup side, tray top (on its
;               handle, the hand's direction fixed along it)
;   traj  [14]  two joint-space via points, as offsets from the straight line between a
;               motion's start and end configurations (rad)
(define (domain kitchen)
  (:requirements :strips :typing)
  (:types station drawer item surface button - object
          vessel carrier - item
          plate - surface)  ; plates only take served food (plate-at, not surface-at)
  (:constants cabinet sink stove dining - station
              tap cook - button)
  (:continuous-types (conf 7) (pose 4) (grasp 2) (traj 14))
  (:predicates
    (robot-at ?s - station)
    (arm-at ?q - conf)
    (handempty)
    (holding ?o - item ?g - grasp)
    (in-hand ?o - item)
    (at ?o - item ?p - pose)
    (in-drawer ?o - item ?d - drawer)
    (open ?d - drawer)
    (cabinet-closed)
    (located ?o - item)
    (in-basin ?o - item)
    (clean ?o - item)
    (in-saucepan ?o - item)
    (cooked ?o - item)
    (on ?o - item ?s - surface)
    (surface-at ?s - surface ?st - station)
    (plate-at ?pl - plate ?st - station)
    (filled ?v - vessel)
    (water-in-saucepan)
    (loaded ?o - item ?c - carrier ?pc - pose)
    (unloaded ?o - item ?st - station)
    (served ?o - item))

  ; --- moving the base: the arm first folds back to a configuration that is collision-free
  (:action move-base
    :parameters (?from ?to - station ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree ?from ?q0 ?t ?q) (CFree ?to ?q ?t ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear ?from ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at ?from) (arm-at ?q0) (handempty))
    :effect (and (robot-at ?to) (not (robot-at ?from)) (arm-at ?q) (not (arm-at ?q0))))

  (:action carry
    :parameters (?from ?to - station ?o - item ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH ?from ?o ?g ?q0 ?t ?q) (CFreeH ?to ?o ?g ?q ?t ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH ?from ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at ?from) (arm-at ?q0) (holding ?o ?g))
    :effect (and (robot-at ?to) (not (robot-at ?from)) (arm-at ?q) (not (arm-at ?q0))))

  ; --- the grocery cabinet
  (:action open-drawer
    :parameters (?d - drawer ?q0 ?q ?q2 - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree cabinet ?q0 ?t ?q) (Handle ?d ?q ?q2)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear cabinet ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at cabinet) (arm-at ?q0) (handempty) (cabinet-closed))
    :effect (and (open ?d) (not (cabinet-closed)) (arm-at ?q2) (not (arm-at ?q0))))

  (:action close-drawer
    :parameters (?d - drawer ?q0 ?q ?q2 - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeDrawer ?d ?q0 ?t ?q) (Handle ?d ?q2 ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearDrawer ?d ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at cabinet) (arm-at ?q0) (handempty) (open ?d))
    :effect (and (cabinet-closed) (not (open ?d)) (arm-at ?q2) (not (arm-at ?q0))))

  (:action inspect
    :parameters (?d - drawer ?o - item)
    :precondition (and (robot-at cabinet) (open ?d) (in-drawer ?o ?d))
    :effect (located ?o))

  (:action pick-from-drawer
    :parameters (?o - item ?d - drawer ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeDrawer ?d ?q0 ?t ?q) (ApproachDrawer ?d ?q)
                      (GraspH ?o ?g) (Grip cabinet ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearDrawer ?d ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at cabinet) (open ?d) (in-drawer ?o ?d) (located ?o)
                       (at ?o ?p) (arm-at ?q0) (handempty))
    :effect (and (holding ?o ?g) (in-hand ?o) (not (in-drawer ?o ?d)) (not (at ?o ?p)) (not (handempty))
                 (arm-at ?q) (not (arm-at ?q0))))

  ; --- the sink
  (:action put-in-basin
    :parameters (?o - item ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH sink ?o ?g ?q0 ?t ?q) (ApproachH sink ?o ?g ?q)
                      (InBasin ?o ?p) (Kin sink ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH sink ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at sink) (arm-at ?q0) (holding ?o ?g))
    :effect (and (at ?o ?p) (in-basin ?o) (handempty) (not (holding ?o ?g)) (not (in-hand ?o))
                 (arm-at ?q) (not (arm-at ?q0))))

  (:action wash
    :parameters (?o - item ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree sink ?q0 ?t ?q) (Press sink tap ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear sink ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at sink) (arm-at ?q0) (handempty) (in-basin ?o))
    :effect (and (clean ?o) (arm-at ?q) (not (arm-at ?q0))))

  (:action pick-from-basin
    :parameters (?o - item ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree sink ?q0 ?t ?q) (Approach sink ?q) (GraspH ?o ?g)
                      (Grip sink ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear sink ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at sink) (arm-at ?q0) (handempty) (in-basin ?o) (at ?o ?p))
    :effect (and (holding ?o ?g) (in-hand ?o) (not (in-basin ?o)) (not (at ?o ?p)) (not (handempty))
                 (arm-at ?q) (not (arm-at ?q0))))

  ; --- the stove
  (:action put-in-saucepan
    :parameters (?o - item ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH stove ?o ?g ?q0 ?t ?q) (ApproachH stove ?o ?g ?q)
                      (InSaucepan ?o ?p) (Kin stove ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH stove ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at stove) (arm-at ?q0) (holding ?o ?g) (clean ?o))
    :effect (and (at ?o ?p) (in-saucepan ?o) (handempty) (not (holding ?o ?g)) (not (in-hand ?o))
                 (arm-at ?q) (not (arm-at ?q0))))

  (:action cook
    :parameters (?o - item ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree stove ?q0 ?t ?q) (Press stove cook ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear stove ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at stove) (arm-at ?q0) (handempty) (in-saucepan ?o) (water-in-saucepan))
    :effect (and (cooked ?o) (arm-at ?q) (not (arm-at ?q0))))

  (:action pick-from-saucepan
    :parameters (?o - item ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree stove ?q0 ?t ?q) (Approach stove ?q) (GraspH ?o ?g)
                      (Grip stove ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear stove ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at stove) (arm-at ?q0) (handempty) (in-saucepan ?o) (at ?o ?p))
    :effect (and (holding ?o ?g) (in-hand ?o) (not (in-saucepan ?o)) (not (at ?o ?p)) (not (handempty))
                 (arm-at ?q) (not (arm-at ?q0))))

  ; --- placing on a surface of the station the robot is at (counters, the dining table)
  (:action place
    :parameters (?o - item ?s - surface ?st - station ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH ?st ?o ?g ?q0 ?t ?q) (ApproachH ?st ?o ?g ?q)
                      (Stable ?o ?p ?s) (Kin ?st ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH ?st ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at ?st) (surface-at ?s ?st) (arm-at ?q0) (holding ?o ?g))
    :effect (and (at ?o ?p) (on ?o ?s) (handempty) (not (holding ?o ?g)) (not (in-hand ?o))
                 (arm-at ?q) (not (arm-at ?q0))))

  (:action pick
    :parameters (?o - item ?s - surface ?st - station ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree ?st ?q0 ?t ?q) (Approach ?st ?q) (GraspH ?o ?g)
                      (Grip ?st ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear ?st ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at ?st) (surface-at ?s ?st) (on ?o ?s) (at ?o ?p) (arm-at ?q0) (handempty))
    :effect (and (holding ?o ?g) (in-hand ?o) (not (on ?o ?s)) (not (at ?o ?p)) (not (handempty))
                 (arm-at ?q) (not (arm-at ?q0))))

  ; --- water for the saucepan: fill the cup under the tap, pour it out over the saucepan
  (:action fill
    :parameters (?v - vessel ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH sink ?v ?g ?q0 ?t ?q) (Fill sink ?v ?g ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH sink ?v ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at sink) (arm-at ?q0) (holding ?v ?g))
    :effect (and (filled ?v) (arm-at ?q) (not (arm-at ?q0))))

  (:action pour
    :parameters (?v - vessel ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH stove ?v ?g ?q0 ?t ?q) (Pour stove ?v ?g ?q)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH stove ?v ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at stove) (arm-at ?q0) (holding ?v ?g) (filled ?v))
    :effect (and (water-in-saucepan) (not (filled ?v)) (arm-at ?q) (not (arm-at ?q0))))

  ; --- serving: cooked food goes on the tray at the stove; the pear rides on the tray to the dining table, then onto a plate.
  ; The tray is picked and placed like any item (by its handle); what stands on it moves with it
  ; (Moved: its pose follows the tray's from where it was loaded to where the tray is now).
  (:action put-on-tray
    :parameters (?o - item ?c - carrier ?s - surface ?p ?pc - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH stove ?o ?g ?q0 ?t ?q) (ApproachH stove ?o ?g ?q)
                      (OnTray ?o ?p ?c ?pc) (Kin stove ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH stove ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at stove) (surface-at ?s stove) (on ?c ?s) (at ?c ?pc) (arm-at ?q0)
                       (holding ?o ?g) (cooked ?o))
    :effect (and (at ?o ?p) (loaded ?o ?c ?pc) (handempty) (not (holding ?o ?g)) (not (in-hand ?o))
                 (arm-at ?q) (not (arm-at ?q0))))

  (:action pick-from-tray
    :parameters (?o - item ?c - carrier ?s - surface ?st - station ?p ?pc ?pc2 ?p2 - pose ?g - grasp
                 ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFree ?st ?q0 ?t ?q) (Approach ?st ?q) (GraspH ?o ?g) (Moved ?p2 ?p ?pc ?pc2)
                      (Grip ?st ?o ?q ?p2 ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (Clear ?st ?other ?there ?q0 ?t ?q)))
                      (Clear ?st ?o ?p2 ?q0 ?t ?q))
    :precondition (and (robot-at ?st) (surface-at ?s ?st) (on ?c ?s) (at ?c ?pc2) (loaded ?o ?c ?pc)
                       (at ?o ?p) (arm-at ?q0) (handempty))
    :effect (and (holding ?o ?g) (in-hand ?o) (unloaded ?o ?st) (not (loaded ?o ?c ?pc)) (not (at ?o ?p))
                 (not (handempty)) (arm-at ?q) (not (arm-at ?q0))))

  (:action serve
    :parameters (?o - item ?pl - plate ?p - pose ?g - grasp ?q0 ?q - conf ?t - traj)
    :constraints (and (Motion ?q0 ?t ?q) (CFreeH dining ?o ?g ?q0 ?t ?q) (ApproachH dining ?o ?g ?q)
                      (Stable ?o ?p ?pl) (Kin dining ?o ?q ?p ?g)
                      (forall (?other - item ?there - pose) (imply (at ?other ?there) (ClearH dining ?o ?g ?other ?there ?q0 ?t ?q))))
    :precondition (and (robot-at dining) (plate-at ?pl dining) (arm-at ?q0) (holding ?o ?g)
                       (unloaded ?o dining))
    :effect (and (served ?o) (at ?o ?p) (on ?o ?pl) (handempty) (not (holding ?o ?g)) (not (in-hand ?o))
                 (arm-at ?q) (not (arm-at ?q0))))
)
