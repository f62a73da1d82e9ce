# Simulation 1 (Fig. 3, 4, S1, S2): two followers, code test OPEN_A15050_A25050
# ROS 2 parameter-file shape: the same file drives `interactive_inference simulate` and
# (later) the ROS 2 nodes via --params-file. Keys: see README "Experiment configs".
/**:
  ros__parameters:
    experiment: sim1_leaderless
    description: "Simulation 1 (Fig. 3, 4, S1, S2): two followers, code test OPEN_A15050_A25050"
    seed: 100
    runs: 100
    trials: 30
    rebuild_every: 2
    maze:
      rows: [".....", ".#.#.", ".....", ".#.#.", "....."]
      red_goal: 10
      blue_goal: 12
      corridor: [7, 11, 15]
      horizon: 9
      plans: ["paper"]
    joint_goal: none
    white:
      role: follower
      start: 19
      alpha: 64.0
      beta: 4.0
      lambda: 0.25
      precision_iterations: 8
    grey:
      role: follower
      start: 3
      alpha: 128.0
      beta: 4.0
      lambda: 0.25
      precision_iterations: 8
    variant:
      efe: full
      a3: salience
      a3_own_salience: code_quirk
      a2_wrong_mass: per_outcome
      state_prior: ln_b_times_x
      likelihood_conditioning: true_process_states
      policy_filter: last_action_only
    between_trials:
      eta: 0.5
      cap: 0.7
      reset_threshold: 0.7

