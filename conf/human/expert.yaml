# A simulated operator who sees only the lidar's view (like the paper's operators), reacts in
# 0.2 s, intervenes in bouts and answers most stagnation alerts.
operator: simulated
simulated:
  map: sensor
  resolution: 0.2          # planning grid (m); the sensor map replans on it
  inflation: 0.3
  lookahead: 0.8
  cruise_speed: 0.8
  reaction_steps: 2
  command_noise: 0.05
  bout_probability: 0.02
  bout_steps: [20, 80]
  alert_response: 0.8
  compensation: none
  replan_every: 20
  safety_distance: 0.7     # m: slows and steers away when the front cone is closer (0 = off)
  stop_distance: 0.45      # m: full stop in front of an obstacle
  safety_median: 1         # beams in a running median of the scan the safety layer reads (odd; 1 = raw)
  stop_turn: add           # once stopped by the safety layer: add (the plan's turn + a turn away) | away (only the turn away)
  clearance_cost: 4.0      # paths keep away from walls: up to 5x cost per metre near them
  comfort_distance: 1.0    # m
  ltp_guidance: false      # picks local target points (HM-DRL; see human/ltp_guide)
  ltp_decision_every: 10
  ltp_error_rate: 0.0
  ltp_when: always         # always: looks whenever LTPs are shown | stalled: only while LTPs may drive | alert: only while the stagnation alert is up
  ltp_margin: 0.0          # m: overrides a driving LTP only when the best shown one is this much nearer (cost-to-go)
  ltp_sight: false         # rank only the shown LTPs whose line from the robot passed the sight test
  ltp_rank: goal           # goal: by cost-to-go from the point | route: + the straight way from the robot to it
  takeover_budget: 1.0     # largest share of robot-steps in control (1: no limit)
  lapse_probability: 0.0    # per engaged step: attention lapses, the stick held still
  lapse_steps: [5, 20]      # steps a lapse lasts
  budget_order: rotate     # rotate (the first place moves each step) | index (robot 0 first)
  doubt_quantile: 0.0      # > 0: also steps in when the policy's doubt exceeds this quantile of recent doubts
  doubt_signal: disagreement  # disagreement (|Q1 - Q2|) | low_q (-min Q)
  doubt_window: 5000       # robot-steps of recent doubts
  doubt_warmup: 1000       # doubts seen before the rule may fire
  danger_distance: 0.0     # m: > 0: also steps in when the nearest return is closer (0 = off)
  pursuit: chord           # chord: pure pursuit lookahead m down the plan | sight: the farthest plan point in clear sight, speed capped for the turn
  pursuit_clearance: 0.4   # m: the clearance a sight shortcut keeps (capped by the plan's own)
  map_update: hits         # sensor map: hits (every return an obstacle for good) | occupancy (returns +1, cells passed through -1)
  carve_range: 5.0         # m: occupancy: cells passed through are counted up to this far from the robot
  join_distance: 0.0       # m: > 0: neighbouring returns closer than this are one surface (cells between marked)
  slow_clearance: 0.0      # m: > 0 (sight): slower below this clearance, a quarter speed at inflation
  carve_margin: 0.0        # m: occupancy: a beam counts the cells it passed only up to this short of its return
  squeeze_inflation: 0.0   # m: > 0: replan at this smaller inflation when no way is left at inflation
  guard_steps: 0           # > 0: velocity guard: roll out each command this many periods, keep the collision rule on the map (0 = off)
  guard_margin: 0.0        # m: slack to the collision rule the guard asks of the pursuit's command
  guard_speeds: 6          # guard samples of v over [0, v_max]
  guard_turns: 11          # guard samples of omega over [-w_max, w_max]
  guard_creep: 0.0         # m/s: the guard's rollout drives at least this fast (the action noise's forward creep)
