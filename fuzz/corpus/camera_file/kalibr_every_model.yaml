cam0:
  camera_model: pinhole
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  resolution: [752, 480]
cam1:
  camera_model: omni
  distortion_model: radtan
  intrinsics: [1.6, 420.0, 421.0, 640.3, 478.9]
  distortion_coeffs: [-0.08, 0.01, 0.0004, -0.0003]
  resolution: [1280, 960]
cam2:
  camera_model: ds
  intrinsics: [-0.172, 0.593, 158.3, 158.3, 255.0, 256.9]
  resolution: [512, 512]
cam3:
  camera_model: eucm
  intrinsics: [0.629, 1.042, 191.1, 191.1, 255.0, 256.9]
  resolution: [512, 512]
