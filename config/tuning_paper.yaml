# vrs tune configuration: the paper's Section 4 tuning problem (Zulkarnain et al.).
#   vrs tune --config config/tuning_paper.yaml --out results/tune
# Keys and defaults: docs/tuning.md (and vehicle_roll_sim/tuning/config.py).
#
# Design variables: the eleven of Table 1 with its bounds under the PAPER-NOTES reading
# (Table 1 prints the spring and damper columns swapped: springs 500-1000 N/m would sag
# 3.6 m, so springs are 20000-40000 N/m and dampers 500-1000 N s/m). Initial design =
# Table 1 = paper_table1.yaml (the VehicleParameters defaults).
# NSGA-II: Table 2. Crossover probability 0.8 is per mating, mutation probability 0.1 per
# variable (Deb's NSGA-II; pymoo SBX(prob=0.8, prob_var=0.5, eta=20) and
# PM(prob=1.0, prob_var=0.1, eta=20)).
# Objective: rmse (RMS of the time-aligned roll-angle difference); `--objective paper`
# gives eqs 16-20 exactly (F = |RMS(sim) - RMS(bench)| + 0.5 w).
# Relative paths: from this file's directory, then its parent (the package root / share
# directory); --handling BAG / --ride BAG override the bags.

model: 14dof
dt: null                        # s; null = the model's default step (2 ms for 14dof)
vehicle: paper_table1.yaml      # base vehicle: everything that is not tuned

objective:
  kind: rmse
  penalty_factor: 0.5           # R_1 = R_2 of eq 20 (kind: paper)
  roll_rate_weight: 0.0         # > 0 adds weight * RMS(roll-rate error) to each objective

benchmarks:
  handling:                     # f1: ISO 3888-1 double lane change at 70 km/h
    bag: bags/dlc_70kmh
    window: [0.0, null]         # s: the whole run
  ride:                         # f2: roll-mode bump (left wheels) at 20 km/h
    bag: bags/roll_bump_20kmh
    window: [5.0, null]         # s: the first 5 s accelerate to 20 km/h and are ignored

symmetric: false                # the paper tunes each corner on its own (Table 1's eleven)
variables:                      # Table 1 (PAPER-NOTES reading): lower, upper, initial
  roll_inertia:        {lower: 100.0,   upper: 1000.0,  initial: 700.0}     # kg m^2, I_r
  spring_stiffness_fr: {lower: 20000.0, upper: 40000.0, initial: 30000.0}   # N/m, K_sfr
  spring_stiffness_fl: {lower: 20000.0, upper: 40000.0, initial: 30000.0}   # N/m, K_sfl
  spring_stiffness_rr: {lower: 20000.0, upper: 40000.0, initial: 30000.0}   # N/m, K_srr
  spring_stiffness_rl: {lower: 20000.0, upper: 40000.0, initial: 30000.0}   # N/m, K_srl
  damping_fr:          {lower: 500.0,   upper: 1000.0,  initial: 750.0}     # N s/m, C_sfr
  damping_fl:          {lower: 500.0,   upper: 1000.0,  initial: 750.0}     # N s/m, C_sfl
  damping_rr:          {lower: 500.0,   upper: 1000.0,  initial: 750.0}     # N s/m, C_srr
  damping_rl:          {lower: 500.0,   upper: 1000.0,  initial: 750.0}     # N s/m, C_srl
  roll_damping:        {lower: 100.0,   upper: 4000.0,  initial: 3495.7}    # N m s/rad, C_phi
  roll_stiffness:      {lower: 100.0,   upper: 60000.0, initial: 56957.0}   # N m/rad, K_phi

nsga2:                          # Table 2
  generations: 500              # generation 1 = the initial population
  population: 30
  crossover_probability: 0.8    # per mating (SBX)
  crossover_eta: 20.0           # SBX distribution index
  crossover_variable_probability: 0.5
  mutation_probability: 0.1     # per variable (polynomial mutation)
  mutation_eta: 20.0            # polynomial mutation distribution index
  seed: 1
  sampling: lhs                 # initial design + Latin hypercube sample of the rest
  include_initial_design: true

workers: null                   # cores for the in-process simulations; null = all
