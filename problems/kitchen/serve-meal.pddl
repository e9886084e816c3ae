; Serve-meal (paper §VI-A): cook the pear (as in cook.pddl), pick it out of the saucepan, set it
; on the tray, carry the tray to the dining table and serve the pear onto a plate. The prior
; over the drawer is uniform; the pear's pose inside its drawer (given for the drawer pulled
; out) is known to 1 cm, the cup's and the tray's exactly. The tray stands at the left end of the
; stove counter; things put down there go to its free right end (the surface stove-top).
(define (problem serve-meal)
  (:domain kitchen)
  (:objects drawer1 drawer2 drawer3 - drawer
            pear - item
            cup - vessel
            tray - carrier
            sink-top stove-top table-middle - surface
            plate1 plate2 - plate
            q-start - conf
            p-pear p-cup p-tray - pose)
  (:init (robot-at cabinet) (arm-at q-start) (handempty) (cabinet-closed) (at pear p-pear)
         (surface-at sink-top sink) (surface-at stove-top stove)
         (surface-at table-middle dining) (plate-at plate1 dining) (plate-at plate2 dining)
         (on cup sink-top) (at cup p-cup) (on tray stove-top) (at tray p-tray))
  (:goal (served pear))
  (:belief
    (known q-start :value (0.0 -0.494 0.0 -1.361 0.0 0.866 0.785))
    (categorical (in-drawer pear drawer2) 0.34 (in-drawer pear drawer1) 0.33 (in-drawer pear drawer3) 0.33)
    (gaussian p-pear :mean (1.29 0.0 0.77 0.0) :std (0.01 0.01 0.0 0.0))
    (known p-cup :value (-0.35 1.72 0.9 -1.5708))
    (known p-tray :value (-0.15 -1.81 0.9 1.5708)))
  (:world kitchen))
