%YAML:1.0
---
H: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 1., 0., 5., 0., 1., -3., 0., 0., 1. ]
