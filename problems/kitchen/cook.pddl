; Cook (paper §VI-A): retrieve and wash the pear, put it in the saucepan, fetch water for it —
; pick the cup from the sink counter, fill it under the tap, pour it into the saucepan — and
; press the cook button. The cup's grasp at the pick must suit the fill and the pour. The
; prior over the drawer is uniform; the pear's pose inside its drawer (given for the drawer
; pulled out) is known to 1 cm, the cup's exactly.
(define (problem cook)
  (:domain kitchen)
  (:objects drawer1 drawer2 drawer3 - drawer
            pear - item
            cup - vessel
            sink-top stove-top - surface
            q-start - conf
            p-pear p-cup - pose)
  (:init (robot-at cabinet) (arm-at q-start) (handempty) (cabinet-closed) (at pear p-pear)
         (surface-at sink-top sink) (surface-at stove-top stove)
         (on cup sink-top) (at cup p-cup))
  (:goal (cooked pear))
  (:belief
    (known q-start :value (0.0 -0.494 0.0 -1.361 0.0 0.866 0.785))
    (categorical (in-drawer pear drawer2) 0.34 (in-drawer pear drawer1) 0.33 (in-drawer pear drawer3) 0.33)
    (gaussian p-pear :mean (1.29 0.0 0.77 0.0) :std (0.01 0.01 0.0 0.0))
    (known p-cup :value (-0.35 1.72 0.9 -1.5708)))
  (:world kitchen))
