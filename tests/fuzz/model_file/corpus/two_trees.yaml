%YAML:1.0
---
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
   reference_force: 5.
hyperparameters:
   method: palpa
   n_trees: 2
   max_depth: 12
   min_sample_count: 2
   active_var_count: 2
   samples_per_estimate: 20
   thesis_samples_per_estimate: 10
   thesis_relative_noise: 2.0000000000000001e-01
   open_set_quantile: 9.9900000000000000e-01
   min_spread_log_mass: 2.0000000000000000e-03
   min_spread_log_stiffness: 5.0000000000000001e-03
   min_spread_mu: 5.0000000000000001e-03
   seed: "1234"
   training_samples: 320
classes:
   -
      label: alpha
      trials: 4
      rigid: 0
      mean: [ -1.9005162061513121e+00, 7.4929156914955399e+00, 0.,
          6.0621991422415744e-01, 4.4032089101269789e-01 ]
      trial_std: [ 1.7763094683702616e-03, 1.6409200717193585e-02, 0.,
          1.2349169433906055e-02, 1.3464490966298740e-02 ]
      estimate_std: [ 3.0102131005934852e-03, 1.0028327553154382e-02, 0.,
          1.0000000000000000e-02, 1.0000000000000000e-02 ]
      spread: [ 4.0269912140960132e-03, 1.9870310055218107e-02, 0.,
          1.6658390849878617e-02, 1.7501214728742127e-02 ]
   -
      label: bravo
      trials: 4
      rigid: 0
      mean: [ -1.3851584017318681e+00, 8.2998414117516539e+00, 0.,
          7.0027365429477850e-01, 5.5313006301468159e-01 ]
      trial_std: [ 2.5048657988639184e-03, 1.3345425679627453e-02, 0.,
          1.1901880166585393e-02, 9.9787677333771311e-03 ]
      estimate_std: [ 2.9966081475121982e-03, 9.9435834536253827e-03, 0.,
          1.0000000000000000e-02, 1.0000000000000000e-02 ]
      spread: [ 4.3879395005007376e-03, 1.7377434749400511e-02, 0.,
          1.6329566788490096e-02, 1.4985853511785326e-02 ]
   -
      label: charlie
      trials: 4
      rigid: 0
      mean: [ -1.2049032348430559e+00, 8.0096960501547585e+00, 0.,
          4.6433245724939215e-01, 3.4324065227738393e-01 ]
      trial_std: [ 3.8367498643770569e-03, 6.8644046748457324e-03, 0.,
          3.4147071474904481e-03, 4.3604638659763212e-03 ]
      estimate_std: [ 3.0028257025165100e-03, 9.9671237315234161e-03, 0.,
          1.0000000000000000e-02, 1.0000000000000000e-02 ]
      spread: [ 5.2666509018057328e-03, 1.3094411289536511e-02, 0.,
          1.1690176427373642e-02, 1.2000568533468953e-02 ]
   -
      label: delta
      trials: 4
      rigid: 1
      mean: [ -1.0484053601606966e+00, 1.6118095650958320e+01, 1.,
          8.9467093917688711e-01, 7.4978279567719985e-01 ]
      trial_std: [ 4.2246660683392979e-03, 0., 0.,
          6.7530705281909379e-03, 1.5777406076294440e-02 ]
      estimate_std: [ 2.9957928562250481e-03, 0., 0.,
          1.0000000000000000e-02, 1.0000000000000000e-02 ]
      spread: [ 5.5518085545510710e-03, 0., 0., 1.3061545144381695e-02,
          1.9337180314003714e-02 ]
forest:
   format: 3
   is_classifier: 1
   var_all: 6
   var_count: 5
   ord_var_count: 5
   cat_var_count: 1
   training_params:
      use_surrogates: 0
      max_categories: 15
      regression_accuracy: 0.
      max_depth: 12
      min_sample_count: 2
      cross_validation_folds: 0
      nactive_vars: 2
   global_var_idx: 1
   var_idx: [ 0, 1, 2, 3, 4 ]
   var_type: [ 0, 0, 0, 0, 0, 1 ]
   cat_ofs: [ 0, 0, 0, 0, 0, 0, 0, 0, 0, 0 ]
   class_labels: [ 0, 1, 2, 3 ]
   missing_subst: [ 0., 0., 0., 0., 0., 0. ]
   oob_error: 0.
   ntrees: 2
   trees:
      -
         nodes:
            -
               depth: 0
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:4, quality:1.6035615539550781e+02,
                      le:4.9252134561538696e-01 }
            -
               depth: 1
               value: 2.
               norm_class_idx: 2
               splits:
                  - { var:1, quality:156., le:7.7520194053649902e+00 }
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
            -
               depth: 2
               value: 2.
               norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:2, quality:164., le:5.0000000000000000e-01 }
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
            -
               depth: 2
               value: 3.
               norm_class_idx: 3
      -
         nodes:
            -
               depth: 0
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:4, quality:1.6585470581054688e+02,
                      le:3.7853321433067322e-01 }
            -
               depth: 1
               value: 2.
               norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:1, quality:1.5714465332031250e+02,
                      le:7.9103708267211914e+00 }
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:4, quality:159., le:6.4478206634521484e-01 }
            -
               depth: 3
               value: 1.
               norm_class_idx: 1
            -
               depth: 3
               value: 3.
               norm_class_idx: 3
end: palpa-recognition-model end
