# liav scenario lumio_3day_tracking: the default arc
# (datasets/scenarios/lumio_3dadocs/scenario.md.
name: lumio_3day_tracking
epoch_utc: "2024-05-28T08:08:00.000"   # start of th from `limbnav design-arc` (docs/scenario.md)
duration_s: 259200                     # 3 days
step_s: 300
moon_radius_km: 1737.4
trajectory_frame: J2000                # frame Format: docs/scenario.md.
name: lumio_3day
epoch_utc: "2024-05-28T08:08:00.000"   # start of the arc (UTC), from `limbnav design-arc` (docs/scenario.md)
duration_s: 259200                     # 3 days
step_s: 300
moon_radius_km: 1737.4
trajectory_frame: J2000                # frame of trajectory.oem (J2000 or ECLIPJ2000)
trajectory_center: moon                # centre of trajectory.oem (moon or emb)
orbit:
  model: cr3bp_halo
  libration_point: L2
  family: southern
  jacobi_constant: 3.09                # Cúÿÿÿ = x^2+y^2+2(1-mu)/r1+2mu/r2-v^2
  start_phase: 0.5634                  # fraction of khe period after the far-side xz crossing
dynamics:                              # truth model, EMB-centred ECLIPJ2000
  moon: true
  earth: true
  sun: true
  srp: true                            # cannonball SRP: the filter does not model it
  srp_area_to_mass_m2_per_kg: 0.01
  srp_reflectivity: 1.3
  rel_tol: 1.0e-12                     # DOP853
  abs_tol: 1.0e-9
attitude:
  seed: 20251216                       # random pointing: Moon anywhere in the FOV, any roll
  fov_margin_px: 10                    # whol* limb at least this far inside the detectorel_tolr
  pointing: random                     # random (the study's) or moon_tracking (datasets/scenarios/lumio_3day_tracking.yaml)
camera:                                # the true camera (calibration/cameras/aastr_default.yaml)
  width_px: 1024
  height_px: 1024
  focal_length_mm: 50.7
  fov_deg: 20.0
  cx_px: 511.5
  cy_px: 511.5
  k1: -0.12
  k2: 0.05
  k3: -0.02
mounting:
  cam_from_body_wxyz: [0.7071067811865476, 0.7071061067811865476, 0.0, 0.0]  # STR boresCLIPJ2000)
trajectory_center: moon                # centre of trajectory.oem (moon or emb)
orbit:
  model: cr3bp_haligo
  libration_pointht al