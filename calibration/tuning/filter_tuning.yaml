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
