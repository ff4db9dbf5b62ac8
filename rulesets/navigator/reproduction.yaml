# yaml-language-server: $schema=../../schemas/reproduction.schema.json
# The reproduction of Beom & Cho (1995), issue 5 item 6: `fuzzyengine reproduce` trains every
# variant below from scratch for each seed, runs the experiments, and checks the claims of the
# issue's "What it must show" list against the bars of the quick independent build (not the
# paper's pictures).  `fuzzyengine reproduce --quick` uses the `quick:` budgets (one seed,
# shorter runs): a smoke test of the whole pipeline, whose verdicts are not the reproduction's.
kind: reproduction
name: navigator (Beom & Cho 1995)
description: >-
  The avoidance behaviour is trained for 35,000 steps (IV-D) in worlds/paper_training.yaml
  with and without the 27 expert seed rules, without learning (alpha = 0) and without
  exploration noise; the goal-seeking behaviour over the eight starts x ten trials (IV-E) of
  worlds/paper_goal_seeking.yaml, as declared (F_2 = pi/2) and with the declared fix of its
  zig-zag (F_2 = pi/8).  The learned rules are then run frozen and noise-free: in the training
  world and the unseen worlds/new_environment.yaml (Figs. 9b, 12), from 20 random free starts
  of 500 steps there, and under the behaviour selector (selector.yaml, derived constants; goal
  seeking trained with F_2 = pi/8)
  against the virtual force field in worlds/local_minimum.yaml and the new environment
  (Figs. 16, 17).
seeds: 5
quick:
  seeds: 1
  variants:
    navigator: {steps: 6000, trials: 3}
    no_seeds: {steps: 6000}
    no_learning: {steps: 3000}
    no_exploration: {steps: 3000}
    fine_steering: {steps: 6000, trials: 3}
  experiments:
    a_learning_curves: {evaluation_steps: 2000}
    b_trajectories: {max_steps: 1000}

variants:
  navigator:
    description: the navigator as declared, with the 27 expert seed rules (both behaviours)
    ruleset: ruleset.yaml
  no_seeds:
    description: avoidance learned from scratch (Fig. 9a)
    ruleset: ablation_no_seeds.yaml
    behaviours: [avoidance]
  no_learning:
    description: no seeds, alpha = 0 (the robot drives on the exploration noise)
    ruleset: ablation_no_learning.yaml
    behaviours: [avoidance]
  no_exploration:
    description: no seeds, no exploration noise (the paper's equations alone)
    ruleset: ablation_no_exploration.yaml
    behaviours: [avoidance]
  fine_steering:
    # Both behaviours: the navigator of the comparison (e) runs on this variant, because with
    # Table I's F_2 = pi/2 the learned goal seeking circles or zig-zags (see c and d) and the
    # selector cannot make up for it; its avoidance is trained exactly as the navigator's.
    description: the navigator with goal seeking at F_2 = pi/8 (beyond the paper, the zig-zag fix)
    ruleset: variant_fine_steering.yaml

experiments:
  a_learning_curves:
    kind: learning_curve
    title: "(a) Avoidance learning: failures per 1,000 steps (Fig. 9)"
    behaviour: avoidance
    variants: {seeds: navigator, no_seeds: no_seeds, no_learning: no_learning,
               no_exploration: no_exploration}
    window: 1000            # the plotted curve (a declared curve window of learning.yaml)
    summary_window: 5000    # the first and last 5,000 steps
    evaluation_steps: 5000  # each noise-free run of the learned rules
    evaluation_worlds: {new_environment: ../../worlds/new_environment.yaml}
  b_trajectories:
    kind: trajectories
    title: "(b) The learned avoidance behaviour, frozen and noise-free (Figs. 9b, 12)"
    controller: {variant: navigator, controller: avoidance}
    max_steps: 2000
    runs:
      training: {world: ../../worlds/paper_training.yaml, start: open_centre,
                 title: training world}
      unseen: {world: ../../worlds/new_environment.yaml, start: S, title: new environment}
  c_goal_trials:
    kind: episodic_trials
    title: "(c) Goal seeking: steps to the goal per trial (Fig. 14)"
    behaviour: goal_seeking
    variants: {paper_F2: navigator, fine_steering: fine_steering}
    # the zig-zag: how often dtheta reverses its sign near the goal's bearing (|psi| < pi/8)
    reversal: {input: psi, output: dtheta, band: 0.39269908169872414}
  d_surfaces_avoidance:
    kind: surfaces
    title: "(d) Learned avoidance surfaces, other suits at 3R, 5R, 7R (Figs. 10, 11)"
    variant: navigator
    behaviour: avoidance
    panels:
      - {output: v, x: d1, y: d3, fixed: {d2: 0.6, d4: 0.6, d5: 0.6}, title: "v, others 3R"}
      - {output: v, x: d1, y: d3, fixed: {d2: 1.0, d4: 1.0, d5: 1.0}, title: "v, others 5R"}
      - {output: v, x: d1, y: d3, fixed: {d2: 1.4, d4: 1.4, d5: 1.4}, title: "v, others 7R"}
      - {output: dtheta, x: d1, y: d3, fixed: {d2: 0.6, d4: 0.6, d5: 0.6}, title: "dtheta, others 3R"}
      - {output: dtheta, x: d1, y: d3, fixed: {d2: 1.0, d4: 1.0, d5: 1.0}, title: "dtheta, others 5R"}
      - {output: dtheta, x: d1, y: d3, fixed: {d2: 1.4, d4: 1.4, d5: 1.4}, title: "dtheta, others 7R"}
      - {output: v, x: d1, y: d5, fixed: {d2: 0.6, d3: 0.6, d4: 0.6}, title: "v, others 3R"}
      - {output: v, x: d1, y: d5, fixed: {d2: 1.0, d3: 1.0, d4: 1.0}, title: "v, others 5R"}
      - {output: v, x: d1, y: d5, fixed: {d2: 1.4, d3: 1.4, d4: 1.4}, title: "v, others 7R"}
      - {output: dtheta, x: d1, y: d5, fixed: {d2: 0.6, d3: 0.6, d4: 0.6}, title: "dtheta, others 3R"}
      - {output: dtheta, x: d1, y: d5, fixed: {d2: 1.0, d3: 1.0, d4: 1.0}, title: "dtheta, others 5R"}
      - {output: dtheta, x: d1, y: d5, fixed: {d2: 1.4, d3: 1.4, d4: 1.4}, title: "dtheta, others 7R"}
  d_surfaces_goal_seeking:
    kind: surfaces
    title: "(d) Learned goal-seeking surfaces over (psi, z) (Fig. 15)"
    variant: navigator
    behaviour: goal_seeking
    panels:
      - {output: v, x: psi, y: z, fixed: {}}
      - {output: dtheta, x: psi, y: z, fixed: {}}
    profiles:
      # at z = 5 m: psi = 0, +-pi/4, +-pi/2, +-3pi/4
      v_by_psi: {output: v, input: psi, fixed: {z: 5.0},
                 values: [0.0, 0.7853981633974483, -0.7853981633974483, 1.5707963267948966,
                          -1.5707963267948966, 2.356194490192345, -2.356194490192345]}
      dtheta_by_psi: {output: dtheta, input: psi, fixed: {z: 5.0},
                      values: [0.0, 0.7853981633974483, -0.7853981633974483,
                               1.5707963267948966, -1.5707963267948966, 2.356194490192345,
                               -2.356194490192345]}
  d_surfaces_fine_steering:
    kind: surfaces
    title: "(d) Goal-seeking surfaces with F_2 = pi/8 (the zig-zag fix, beyond the paper)"
    variant: fine_steering
    behaviour: goal_seeking
    panels:
      - {output: v, x: psi, y: z, fixed: {}}
      - {output: dtheta, x: psi, y: z, fixed: {}}
  e_comparison:
    kind: comparison
    title: "(e) Navigator against the virtual force field (Figs. 16, 17)"
    controllers:
      navigator: {variant: fine_steering, controller: navigator}
      force_field: {variant: fine_steering, controller: force_field}
      # the learned behaviours under the selector with Table I's constants (model.md, "Scale trap")
      paper_selector: {variant: navigator, controller: navigator, overlay: selector_paper.yaml}
    max_steps: 2000
    records: [Gamma, potential.E_rep]   # the switch's state and the repulsive potential
    runs:
      local_minimum: {world: ../../worlds/local_minimum.yaml, start: S, goal: G,
                      title: local minimum}
      new_environment: {world: ../../worlds/new_environment.yaml, start: S, goal: G,
                        title: new environment}
  random_starts:
    kind: random_starts
    title: Generalisation from 20 random free starts of 500 steps in the new environment
    world: ../../worlds/new_environment.yaml
    episodes: 20
    max_steps: 500
    clearance: 0.2        # the rim >= R from every obstacle (as `fuzzyengine run --random-starts`)
    goal_distance: 0.0    # the avoidance behaviour has no goal
    controllers:
      seeds: {variant: navigator, controller: avoidance}
      no_seeds: {variant: no_seeds, controller: avoidance}
      untrained: {ruleset: ablation_no_seeds.yaml, controller: avoidance}

claims:
  - section: Avoidance learns fast
    claim: "Without learning: failures per 1,000 steps (first 5,000 steps)"
    measure: a_learning_curves/no_learning/fail_first
    bar: {between: [13, 20]}
  - section: Avoidance learns fast
    claim: "With learning, 27 seeds: failures per 1,000 steps over the first 5,000 steps"
    measure: a_learning_curves/seeds/fail_first
    bar: {at_most: 2.5}
  - section: Avoidance learns fast
    claim: "With learning, 27 seeds: failures per 1,000 steps over the last 5,000 steps"
    measure: a_learning_curves/seeds/fail_last
    bar: {at_most: 0.3}
  - section: Avoidance learns fast
    claim: "With learning, no seeds: failures per 1,000 steps over the first 5,000 steps"
    measure: a_learning_curves/no_seeds/fail_first
    bar: {at_most: 2.5}
  - section: Avoidance learns fast
    claim: "With learning, no seeds: failures per 1,000 steps over the last 5,000 steps"
    measure: a_learning_curves/no_seeds/fail_last
    bar: {at_most: 0.3}
  - section: Generalisation from random starts (new environment, frozen rules)
    claim: "Learned (27 seeds): episodes of 20 that end in a failure"
    measure: random_starts/seeds/failed
    bar: {at_most: 4}
  - section: Generalisation from random starts (new environment, frozen rules)
    claim: "Learned (27 seeds): episodes of 20 with a collision"
    measure: random_starts/seeds/collided
    bar: {at_most: 2}
  - section: Generalisation from random starts (new environment, frozen rules)
    claim: "Learned (no seeds): episodes of 20 that end in a failure"
    measure: random_starts/no_seeds/failed
    bar: {at_most: 4}
  - section: Generalisation from random starts (new environment, frozen rules)
    claim: "Learned (no seeds): episodes of 20 with a collision"
    measure: random_starts/no_seeds/collided
    bar: {at_most: 2}
  - section: Generalisation from random starts (new environment, frozen rules)
    claim: "Untrained: episodes of 20 that end in a failure"
    measure: random_starts/untrained/failed
    bar: {equals: 20}
  - section: No loitering counted as success
    claim: "27 seeds: free-space cells (0.5 m) visited over the last 5,000 steps (our bar; the issue gives none)"
    measure: a_learning_curves/seeds/cells_last
    bar: {at_least: 50}
  - section: No loitering counted as success
    claim: "27 seeds: distance travelled (m) over the last 5,000 steps (our bar: half of cruising 0.2 m/s)"
    measure: a_learning_curves/seeds/travel_last
    bar: {at_least: 125}
  - section: Exploration is necessary
    claim: "No exploration: max |omega_2| (steering weights), exactly"
    measure: a_learning_curves/no_exploration/max_weight_dtheta
    bar: {equals: 0}
  - section: Exploration is necessary
    claim: "No exploration: failures per 1,000 steps over the last 5,000 steps (steering never learns)"
    measure: a_learning_curves/no_exploration/fail_last
    bar: {at_least: 2.5}
  - section: Goal seeking
    claim: "Share of the 8 x 10 trials that reach the goal"
    measure: c_goal_trials/paper_F2/reached_share
    bar: {equals: 1}
  - section: Goal seeking
    claim: "The first start's steps to the goal fall from trial 1 to trial 10 (1 = yes)"
    measure: c_goal_trials/paper_F2/first_start_falls
    bar: {equals: 1}
  - section: Goal seeking
    claim: "Learned v at z = 5 m is largest at psi = 0 (1 = yes)"
    measure: d_surfaces_goal_seeking/profiles/v_by_psi_peak_first
    bar: {equals: 1}
  - section: Goal seeking
    claim: "Learned v at z = 5 m falls as |psi| grows (1 = yes)"
    measure: d_surfaces_goal_seeking/profiles/v_by_psi_falls_away
    bar: {equals: 1}
  - section: Goal seeking
    claim: "F_2 = pi/2 (Table I): noise-free path over the straight line (our bar)"
    measure: c_goal_trials/paper_F2/eval_path_ratio
    bar: {at_most: 1.2}
  - section: Goal seeking
    claim: "F_2 = pi/8 (declared fix): noise-free path over the straight line (our bar)"
    measure: c_goal_trials/fine_steering/eval_path_ratio
    bar: {at_most: 1.2}
  - section: Goal seeking
    claim: "F_2 = pi/8 (declared fix): share of the 8 x 10 trials that reach the goal"
    measure: c_goal_trials/fine_steering/reached_share
    bar: {equals: 1}
  - section: The selector (derived constants) against the force field
    claim: "Navigator: runs of 2 (local minimum, new environment) at the goal with no collision"
    measure: e_comparison/navigator/runs_clean
    bar: {equals: 2}
  - section: The selector (derived constants) against the force field
    claim: "Force field: runs of 2 that collide, stall or do not arrive"
    measure: e_comparison/force_field/runs_failed
    bar: {at_least: 1}
  - section: The selector (derived constants) against the force field
    claim: "Paper's constants (Table I): runs of 2 that collide, stall or do not arrive"
    measure: e_comparison/paper_selector/runs_failed
    bar: {at_least: 1}
  - section: The selector (derived constants) against the force field
    claim: "Paper's constants: median |E_rep| per step in the new environment"
    measure: e_comparison/paper_selector_in_new_environment/potential_E_rep_absmedian
    bar: {at_most: 0.004}
  - section: The selector (derived constants) against the force field
    claim: "Paper's constants: largest Gamma in the new environment (0.5 + 0.0003: not bistable)"
    measure: e_comparison/paper_selector_in_new_environment/Gamma_max
    bar: {at_most: 0.5003}
  - section: The selector (derived constants) against the force field
    claim: "Paper's constants: smallest Gamma in the new environment (0.5 - 0.0003)"
    measure: e_comparison/paper_selector_in_new_environment/Gamma_min
    bar: {at_least: 0.4997}
