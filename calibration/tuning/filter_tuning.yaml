# limbnav filter tuning record (issue 13; docs/filter.md "Tuning without the
# evaluation's truth"). Which simulated datasets tuned the default
# configuration (the limb calibration and the filter's noise levels and time
# constants), and which ones evaluate it. A dataset is `limbnav simulate
# --replica N` of the default scenario (sim/scenario.h ReplicaScenario: its
# own pointing, image-noise, roughness and knowledge seeds). The evaluation
# is run once, after the tuning is frozen; tests/tuning_seeds_test.cc fails
# when a seed of an evaluation dataset is a seed of a tuning dataset, or when
# the campaign seeds coincide. scripts/statistics_results.sh reads this file.
format: limbnav-filter-tuning-1
scenario: default
tuning:
  # Replicas used for tuning; 0 (the default dataset itself) tuned the filter
  # before issue 13 (docs/filter.md, the 20-run scans), 101 calibrated the
  # limb chain in issue 11: both count as tuning data.
  replicas: [0, 101, 102, 103]
  # The replicas the issue-13 tuning campaigns ran on (102 and 103 were
  # dropped: a realistic render costs about 15 CPU minutes), and their draws.
  campaign_replicas: [0, 101]
  draws_per_dataset: 20
  campaign_seed: 7
evaluation:
  replicas: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  draws_per_dataset: 50
  campaign_seed: 1
# The filter settings frozen by the tuning (docs/filter.md "Tuning without
# the evaluation's truth": 20 draws on each tuning replica, the rule fixed
# before; /work/data/ind/tune-*/summary.json of scripts/statistics_results.sh
# step tune). The evaluation passes them to montecarlo on top of the default
# configuration. nominal: the consider sigmas of the budget with b's time
# constant 24 h, the only setting with the ANEES and the NIS inside and the
# smallest boresight RMS; overexposed: no setting was consistent; the radius
# bias estimated with the budget's prior, b at 0.6 h, closest to consistent.
frozen:
  nominal: "--bias_tau_h 24 --consider_radius_bias_px 0.040 --consider_sun_offset_px 0.019"
  overexposed: "--estimate_radius_bias on --consider_radius_bias_px 2.77 --consider_sun_offset_px 0"
