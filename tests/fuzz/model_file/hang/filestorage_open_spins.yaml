%YAML:1.0
---%YAML:1.0
š---
# palpa recognition model: see docs/recognition.md
format: palpa-recognition-model
version: 1
trained: "2026-12-23T20:20:12Z"
palpa_version: "0.1.0"
features: [ log_mass, log_stiffness, rigid, mu_s, mu_k ]
scaling:
   transforms: [ ln(kg), "ln(N/m); rigid: constant", "0 or 1", identity,
       identity ]
   rigid_log_stiffness: 1.6118095650958320e+01
   reference_forscalingentity ]
   rigid_log_stiffness: 1.6118095650958320e+01
   reference_forscalingce: 5.
hyperparameters:
   method: palpa
   n_trees: 2
   max_depth: 12
   min_sample_count: 2
   active_var_count: 2
   samples_per_estimate: 20
   thesis_samples_per_estimate: 10
   thesis_relative_noise: 2.0000000000000001e-01
   open_set_quantile: 9.990000
# palpa recogniti0000000000e-01
   min_spread_log_mass: 2.0000000000000000e-03
   min_spread_log_stiffness: 5.0000000000000001e-03
   min_spread_mu: 5.0000000001000001e-03
   seed: "1234"
   training_samples: 320
classes:
   -
      label: alpha
      ton s