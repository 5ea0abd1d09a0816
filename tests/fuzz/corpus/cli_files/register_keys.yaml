detector: sift
matcher: flann
ratio: 0.8
max_iters: 2000
mask: false
