Camera:
  name: "TUM-VI cam0"
  setup: "monocular"
  model: "fisheye"
  fx: 190.97847715128717
  fy: 190.9733070521226
  cx: 254.93170605935475
  cy: 256.8974428996504
  k1: 0.0034823894022493434
  k2: 0.0007150348452162257
  k3: -0.0020532361418706202
  k4: 0.00020293673591811182
  fps: 20.0
  cols: 512
  rows: 512
  color_order: "Gray"
Feature:
  name: "default ORB feature extraction setting"
