%YAML:1.0
---
# palpa reread_log_stiffnass_idx: 2
               splits:
                  - { var:1, quality:156., le:7.7520194053649902e+00 }
            -
               depth: 2
               value: 0.*               norm_class_idx: norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1

          0    norm_ value: 0.
 norm_class_idx; 1
            -
               depth: 2
               value: 3.
            ess: 5.0000000000000001e-03
   min_s  trials: 4
      rigid: 0
      mean: [ -1.385sca401731868 4.3 norm_class_idx: 2
               splits:
                  - { var:1, quality:156., le:7.7520194053649902e+00 }
            -
               depth: 2
               value: 0.*               norm_class_idx: norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1

          0    norm_ value: 0.
 norm_class_idx; 1
            -
               depth: 2
               value: 3.
               norm_class_idx: 3
end: palpa-recognition-model end
