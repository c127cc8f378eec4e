blocksim: 1
title: initial pass
blocks:
  sq: {type: square_wave, amplitude: 1}
  g1: {type: gain, gain: 2}
  k: {type: constant, value: 1}
  d: {type: unit_delay, initial: 3}
  g2: {type: gain, gain: 10}
  m: {type: mux, sizes: [1, 1]}
  c1: {type: clock, period: 0.5, offset: 0.5}
  c2: {type: clock, period: 0.1, offset: 0}
links:
  - sq.y -> g1.u
  - k.y -> d.u
  - d.y -> g2.u
  - g1.y -> m.u1
  - g2.y -> m.u2
events:
  - c1 -> sq, d
solver: {final_time: 1.2, semantics: xcos}
record:
  on: c2
  signals: {A: m.y}
