# vrs tune configuration: the C-Class of the real CarSim run in ../shared/carsim (double
# lane change at 120 km/h, closed-loop driver; CarSim 2022.0 example content, GPL-3.0:
# it stays outside the repository, and so does the bag made from it).
#
# First import the run (once; results/ is not tracked, nor installed):
#   vrs import-carsim ../shared/carsim/export_csv_dlc120_cclass --out results/carsim/cclass_dlc120
# which writes the bag and, beside it, vehicle.yaml: the vehicle parameters read from the
# run's LastRun_echo.par (docs/carsim.md gives the rules). Then:
#   vrs tune --config config/tuning_cclass.yaml --out results/cclass
# (or through ROS: tuner_node with config:=config/tuning_cclass.yaml, docs/tuning.md).
# Relative paths: from this file's directory, then its parent (the repository root).
#
# Base vehicle: the .par parameters (vehicle.yaml); everything that is not tuned stays so.
# Handling test (f1): the CarSim DLC itself, the whole 6.3 s, driven by CarSim's steering
# (the road-wheel angles Steer_L1/R1) and speed; reference = CarSim's roll angle.
# Ride test (f2): the fixtures hold no bump run of this vehicle, so the ride benchmark is a
# twin: the paper's roll-mode bump (left wheels over 0.075 m x 2.44 m at 20 km/h, compared
# from 5 s) simulated with the 14-DOF model and the .par parameters. The .par design
# therefore scores f2 = 0, and f2 measures how far a design's bump response strays from
# the .par vehicle's while f1 pulls its DLC roll towards CarSim's: the front trades
# matching CarSim in the DLC against keeping the .par ride behaviour.
#
# Bounds around the .par values (p), as factors (so an --extended-physics import works too):
# springs 0.5 p - 1.5 p, dampers 0.5 p - 2 p,
# roll_inertia 0.5 p - 1.5 p, roll_stiffness (the anti-roll bars, MX_AUX) 0 - 2 p;
# roll_damping: the .par has none (0), bounds 0 - 4000 N m s/rad (the paper's upper bound).
# The .par values these are built from: roll_inertia 536.6 kg m^2 (IXX_SU); springs
# 24831.4 N/m front, 19421.8 N/m rear (wheel rates); dampers 4354.0 N s/m front,
# 2969.9 N s/m rear (linearised wheel damping); roll_stiffness 42001.1 N m/rad.
# Initial design = the .par values (the variables take their initial value from vehicle).

model: 14dof
dt: null                        # s; null = the model's default step (2 ms)
vehicle: results/carsim/cclass_dlc120/vehicle.yaml   # base vehicle: the .par parameters

objective:
  kind: rmse                    # RMS of the time-aligned roll-angle difference
  roll_rate_weight: 0.0         # CarSim's roll rate is derived (gradient of Roll) here

benchmarks:
  handling:                     # f1: the CarSim DLC at 120 km/h
    bag: results/carsim/cclass_dlc120
    window: [0.0, null]         # the whole run
  ride:                         # f2: twin roll bump of the .par vehicle (see above)
    twin:
      scenario: roll_bump
      vehicle: results/carsim/cclass_dlc120/vehicle.yaml
      speed_kmh: 20
    window: [5.0, null]         # the first 5 s accelerate to 20 km/h

variables:                      # bounds as factors of the .par value; initial = the .par value
  roll_inertia:        {scale: [0.5, 1.5]}
  spring_stiffness_fr: {scale: [0.5, 1.5]}  # left = right (symmetric: true, the default)
  spring_stiffness_fl: {scale: [0.5, 1.5]}
  spring_stiffness_rr: {scale: [0.5, 1.5]}
  spring_stiffness_rl: {scale: [0.5, 1.5]}
  damping_fr:          {scale: [0.5, 2.0]}
  damping_fl:          {scale: [0.5, 2.0]}
  damping_rr:          {scale: [0.5, 2.0]}
  damping_rl:          {scale: [0.5, 2.0]}
  roll_damping:        [0.0, 4000.0]        # N m s/rad; the .par has 0
  roll_stiffness:      {scale: [0.0, 2.0]}

nsga2:                          # Table 2 operators; a smaller budget than the paper's
  generations: 60
  population: 30
  seed: 1

workers: null                   # cores for the in-process simulations; null = all
