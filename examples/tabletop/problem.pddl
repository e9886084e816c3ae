; Carry block b1 over the wall onto the tray. The robot believes the block stands at
; x = 0.35 m, to 1 cm; the simulation has it at 0.342 m (the block's :at below), which the
; robot learns only by looking.
(define (problem over-the-wall)
  (:domain tabletop)
  (:objects b1 - block
            tray - region
            q-init - conf
            p-b1 - pose)
  (:init (arm-at q-init) (handempty) (at b1 p-b1))
  (:goal (in b1 tray))
  (:belief
    (known q-init :value (1.2 -1.0))
    (gaussian p-b1 :mean (0.35) :std (0.01)))
  (:world tabletop
    (arm :base (0 0.25) :links (0.45 0.4) :limits ((-1 3) (-2.8 2.8)))
    (table :low 0 :high 0.9)
    (block b1 :width 0.06 :height 0.05 :at 0.342)
    (region tray :low 0.62 :high 0.8)
    (obstacle wall :low (0.48 0) :high (0.53 0.15))))
