; Move one disc from the left of the table into the goal region on the right.
(define (problem pick-place)
  (:domain planar)
  (:objects d1 - disc
            goal - region
            q-init - conf
            p-d1 - pose)
  (:init (arm-at q-init) (handempty) (at d1 p-d1))
  (:goal (in d1 goal))
  (:belief
    (known q-init :value (1.2 0.3))
    (gaussian p-d1 :mean (-0.35 0.45) :std (0.005 0.005)))
  (:world planar
    (arm :links (0.5 0.4) :limits ((-3.1 3.1) (-2.6 2.6)))
    (table :low (-1 -1) :high (1 1))
    (disc d1 :radius 0.05)
    (region goal :low (0.45 -0.35) :high (0.7 -0.1))))
