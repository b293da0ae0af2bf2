# hmrl's LTP defaults: the paper's LTP settings (Table 1) with seven changes, each chosen by an
# experiment on scenarios disjoint from the reported ones (docs/results.md):
# - the weights swapped towards the goal (w1 = 0.7, w2 = 1.3): on evaluation scenarios 0-199 of
#   env=trap_field Table 1's w1 = 1.3, w2 = 0.7 made the robot wander and collide ("Choosing
#   the LTP defaults");
# - engage: stalled, stall_steps: 25 (2.5 s without 0.2 m of new progress towards the goal):
#   LTPs drive only while the policy is stuck; always-on LTPs cost the policies that cope
#   ("When LTPs engage", tuning range 100000-100099 of the five suite families);
# - pull_back with obstacle_clearance 0.5 m (collision 0.35 m + 0.15 m): points are kept clear
#   of obstacles instead of lying on the free space's boundary (same experiment);
# - goal_distance: revealed: d_g is the path length on the map the robot's lidar revealed in
#   the episode, not the straight line, so points behind a wall already seen (inside a U, the
#   start room's far wall) stop looking near the goal ("d_g along the revealed map", same
#   tuning range);
# - freeze_steps: 10: a point the robot has neither moved 0.1 m nor turned 0.5 rad towards for
#   1 s (at w_max = 1 rad/s it could have turned twice that) counts as unreachable. Most times
#   trapped with LTPs were the policy standing still facing a point to its side or behind
#   ("What trapped means with LTPs", docs/ltp.md); 10 steps did better than 20 on the
#   tuning range, 5 (0.5 s) would give up on a robot turning at full rate;
# - still_steps: 10: a robot that has stayed within 0.1 m of one place for 1 s (turning in
#   place included) counts as stalled at once, without waiting the 25 steps of no progress:
#   with those 25 steps, a turn-round in a dead end (pi at 1 rad/s: 31 steps) was counted as
#   trapped by the paper's 50-step rule; on the tuning range times trapped fell by 23-45 % in
#   cul-de-sacs, rooms and office at equal success (stall_steps 15 instead: less so;
#   docs/ltp.md, "Standing still counts as a stall");
# - turn_angle: 1.5: a robot that has stood still for turn_steps (0.5 s) while its LTP lies
#   1.5 rad or more off its heading (at the edge of the 180-degree lidar view or behind it)
#   turns in place towards it (a rotate recovery, hmrl.ltp.turning): the policies dithered
#   beside such points instead of turning round. On the tuning range: cul-de-sacs +8.3
#   points (+3 / +7 / +15 by policy), collisions there 12.3 -> 5.3 %, the other families
#   within -2.3..+1.0; 1.0 rad did less in the cul-de-sacs (+6.0) and counted more times
#   trapped; the sweep check turn_clearance (no turn that brings a near seen cell into view)
#   lost most of the rescue (docs/ltp.md, "Turning round towards a point behind").
# - sight_clearance: 0.2: the LTP that drives is the best ranked of the shown ten whose straight
#   line from the robot passes no return nearer than 0.2 m (revealed-map cells: 0.1 m from
#   their centres), i.e. does not run through or along an obstacle; less than the 0.35 m
#   collision distance on purpose, so lines that graze a door jamb, which the policy drives
#   round, stay allowed (0.3 and 0.4 left the robot circling in the start room, 0.15 did
#   less). Tuning range A: +2.8 points over the five families (+0.8 / +0.6 / +7.0 by policy),
#   office +6.3 [+0.1, +12.6], collisions lower in every family; range B (110000-110099):
#   +2.1 [+1.0, +3.1] (docs/ltp.md, "Only points the robot can drive to straight").
# The default of ltp_drl and hmdrl; ltp=paper is Table 1 (LTPs always engaged).
defaults:
  - paper
  - _self_
w1: 0.7
w2: 1.3
engage: stalled
stall_steps: 25
pull_back: true
obstacle_clearance: 0.5
goal_distance: revealed
freeze_steps: 10
still_steps: 10
turn_angle: 1.5
sight_clearance: 0.2
