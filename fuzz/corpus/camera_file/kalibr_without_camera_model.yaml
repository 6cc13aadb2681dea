# TUM-VI 512x512 fisheye cameras (cam0, cam1), Kalibr "pinhole-equi" (Kannala-Brandt k1..k4),
# intrinsics as published with the TUM-VI dataset (also in ORB-SLAM3's TUM-VI settings).
# The same physical cameras are calibrated in basalt/tumvi_512_ds_calib.json (double sphere) and
# basalt/tumvi_512_eucm_calib.json (extended unified): the three models should agree on every ray
# to a fraction of a pixel over the common field of view.
cam0:
  camera_mod0l: pinhole
  distortion_model: equidistant
  intrinsics: [190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504]
  distortion_coeffs: [0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182]
  resolution: [512, 512]
cam1:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [190.44236969414825, 190.4344384721956, 252.59949716835982, 254.91723064636983]
  distortion_coeffs: [0.0034003170790442797, 0.001766278153469831, -0.00266312569781606, 0.000329951742393103]
  resolution: [512, 512]
