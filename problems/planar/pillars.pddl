; The straight way from the arm's start to the disc passes through pillar w1, so the arm must
; fold its elbow on the way; the carried disc must then miss pillar w2. The disc's position is
; uncertain (2 cm): the belief over it is a set of weighted samples from an earlier
; observation.
(define (problem pillars)
  (:domain planar)
  (:objects d1 - disc
            bin - region
            q-init - conf
            p-d1 - pose)
  (:init (arm-at q-init) (handempty) (at d1 p-d1))
  (:goal (in d1 bin))
  (:belief
    (known q-init :value (0.0 0.0))
    (samples p-d1 :values ((0.0 0.62) (0.02 0.6) (-0.015 0.61) (0.01 0.64))
                  :weights (0.4 0.3 0.2 0.1)))
  (:world planar
    (arm :links (0.5 0.4) :limits ((-3.1 3.1) (-2.6 2.6)))
    (table :low (-1 -1) :high (1 1))
    (disc d1 :radius 0.04)
    (pillar w1 :center (0.62 0.42) :radius 0.06)
    (pillar w2 :center (-0.25 0.3) :radius 0.05)
    (region bin :low (-0.65 0.2) :high (-0.45 0.4))))
