; Two discs into one narrow region (25 x 14 cm) that holds them only side by side: a first
; placement in the middle of the region would leave no room for the second, so the two
; placements must be chosen together.
(define (problem two-discs)
  (:domain planar)
  (:objects d1 d2 - disc
            shelf - region
            q-init - conf
            p-d1 p-d2 - pose)
  (:init (arm-at q-init) (handempty) (at d1 p-d1) (at d2 p-d2))
  (:goal (and (in d1 shelf) (in d2 shelf)))
  (:belief
    (known q-init :value (1.57 0.0))
    (gaussian p-d1 :mean (-0.4 0.4) :std (0.005 0.005))
    (gaussian p-d2 :mean (-0.55 0.2) :std (0.005 0.005)))
  (:world planar
    (arm :links (0.5 0.4) :limits ((-3.1 3.1) (-2.6 2.6)))
    (table :low (-1 -1) :high (1 1))
    (disc d1 :radius 0.05)
    (disc d2 :radius 0.05)
    (region shelf :low (0.4 -0.52) :high (0.65 -0.38))))
