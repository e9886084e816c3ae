; Retrieve (paper §VI-A): find the pear in one of the three drawers and pick it up. The prior
; over the drawer is uniform; the pose of the pear inside its drawer (given for the drawer
; pulled out) is known to 1 cm.
(define (problem retrieve)
  (:domain kitchen)
  (:objects drawer1 drawer2 drawer3 - drawer
            pear - item
            q-start - conf
            p-pear - pose)
  (:init (robot-at cabinet) (arm-at q-start) (handempty) (cabinet-closed) (at pear p-pear))
  (:goal (in-hand pear))
  (:belief
    (known q-start :value (0.0 -0.494 0.0 -1.361 0.0 0.866 0.785))
    (categorical (in-drawer pear drawer2) 0.34 (in-drawer pear drawer1) 0.33 (in-drawer pear drawer3) 0.33)
    (gaussian p-pear :mean (1.29 0.0 0.77 0.0) :std (0.01 0.01 0.0 0.0)))
  (:world kitchen))
