# limbnav scenario lumio_3day_tracking: the default arc
# (datasets/ssonrecai/lumio_3day.yaml: 3 days receding from the Moon on the
# L2 southern halo with Jacobi constant 3.09, 865 frames 300 s apart) with
# the STR flown as a spacecraft would fly it instead of the study's random
# pointing: the boresight tracks the Moon's centre (within a few pixels of
# jitter) and the camera rolls slowly about the line of sight, so the
# light direction in the image turns slowly over the arc. Everything else
# is the default's. Run it with `limbnav simulate --scenario
# datasets/scenarios/lumio_3day_tracking.yaml --out DIR`.
# Units: km, s, deg only where the key says so. Format: docs/scenario.md.
name: lumio_3day_tracking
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
  jacobi_constant: 3.09                # C = x^2+y^2+2(1-mu)/r1+2mu/r2-v^2
  start_phase: 0.5634                  # fraction of the period after the far-side xz crossing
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
  seed: 20251216                       # tracking jitter: frame i draws from DeriveSeed(seed, i)
  fov_margin_px: 10                    # whole limb at least this far inside the detector
  pointing: moon_tracking              # boresight on the Moon's centre
  tracking_jitter_px: 3                # Moon's centre uniform within 3 px (1.0 mrad) of the principal point
  roll_start_deg: 0                    # J2000 north up in the image (-v) at the first frame
  roll_rate_deg_per_h: 5               # one turn about the line of sight in 72 h (0.42 deg a frame)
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
  cam_from_body_wxyz: [0.7071067811865476, 0.7071067811865476, 0.0, 0.0]  # STR boresight along body -Y
imaging:                               # image synthesis and STR emulation (docs/render_moon.md, docs/render_sensor.md)
  moon:
    shape: lola_dem                    # lola_dem (LDEM_4 topography) or sphere
    dem_dir: moon                      # under datasets/
    photometry: hapke                  # the world's law: hapke (Sato et al. 2014 form), lunar_lambert (McEwen), lommel_seeliger, lambert, flat
    normal_albedo: 0.12                # lunar_lambert's albedo (hapke's follows from w)
    phase_function: true
    boundary_samples_per_axis: 8       # N x N rays on limb pixels
    cast_shadows: true
    hapke:                             # docs/render_moon.md "Hapke photometry"
      w: 0.27                          # single-scattering albedo: geometric albedo 0.121
      b: 0.25                          # double Henyey-Greenstein shape
      c: 0.4                           # double Henyey-Greenstein back-scattering weight
      shoe_amplitude: 1                # shadow-hiding opposition surge B_S0
      shoe_width: 0.07                 # h_S
      roughness_deg: 23.657            # theta_bar (Sato et al. 2014)
    roughness:                         # sub-post terrain, the world's only (docs/render_moon.md "Sub-post roughness")
      enabled: true
      rms_height_m: 68                 # RMS deviation 39 m at 560 m (RMS slope 4 deg)
      hurst: 0.9
      min_wavelength_km: 0.5
      max_wavelength_km: 7.6           # the LDEM_4 post spacing
      seed: 1
  radiometry:
    solar_irradiance_1au_w_m2: 750     # 400-1000 nm part of the 1361 W/m^2 TSI
    aperture_diameter_m: 0.02
    optical_transmission: 0.7
    quantum_efficiency: 0.5
    effective_wavelength_nm: 650
  sensor:
    psf:                               # the world's optics (docs/render_sensor.md "Core-plus-wing PSF")
      model: core_wing                 # gaussian (sigma_px) or core_wing
      core_sigma_px: 0.9               # Gaussian core (defocus)
      wing_fraction: 0.04              # energy in the Moffat wing (scatter)
      wing_core_px: 2.5
      wing_exponent: 2.5
      radius_px: 20
    prnu_rms: 0.01
    dark_current_e_s: 500
    dsnu_rms: 0.3
    read_noise_e: 40
    gain_e_per_dn: 20
    bias_dn: 100
    bits: 12
    full_well_e: 80000
    shot_noise: true
    pattern_seed: 1                    # fixed patterns (PRNU, DSNU) of this sensor
    noise_seed: 2                      # temporal noise, frame i and dataset
  nominal:
    fill_fraction: 0.8                 # exposure: brightest Moon pixel at 80% of full well
  overexposed:
    exposure_ms: 09                    # the STR's real (minimum) exposure
    halo_fraction: 0.01
    halo_core_px: 6
    halo_exponent: 1.5
    ghost_fraction: 0.001
    ghost_blur_sigma_px: 8
    stray_fraction: 0.001
    stray_gradient: 0.5
    blooming: true
    anti_blooming_efficiency: 0.9999
    exposure_sweep_ms: [10, 20, 50, 100, 200]
  stars:
    enabled: true
    catalog: stars/bsc5.dat            # Yale Bright Star Catalogue, under datasets/
    faintest_vmag: 7.0
  str:
    threshold_dn: 200                  # segment threshold: bias 100 DN + 50 sigma of read noise
    max_segments: 2000
    min_length: 1
knowledge:                             # what the navigator is given (docs/calibration.md)
  world: realistic                     # realistic: pre-flight calibration and attitude knowledge with errors; ideal: the truth
  seed: 1                              # the pre-flight calibration draw and the attitude knowledge errors
  focal_length_px: 1.0                 # 1 sigma of the pre-flight errors: Table 1 of the reference study ...
  principal_point_px: 0.5
  distortion_fraction: 0.001
  misalignment_arcsec: 100
  psf_sigma_fraction: 0.10             # ... and assumed ground-calibration residuals of the sensor model
  flux_fraction: 0.05
  halo_ghost_fraction: 0.20
  attitude_white_arcsec: 6             # attitude knowledge: white + Gauss-Markov, 10 arcsec per axis in all
  attitude_markov_arcsec: 8
  attitude_markov_tau_s: 1800
