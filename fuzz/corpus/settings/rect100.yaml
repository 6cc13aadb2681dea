%YAML:1.0
Rig.type: rect100
Optimization.metric: ra2
Initializer.inlierMetric: algebraic
