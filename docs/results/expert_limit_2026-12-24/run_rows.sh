#!/usr/bin/env bash
# Session 53 (prereg addendum 72): the stack of session 48's smdgohl on mad2 and mas (train.sh).
#   run_rows.sh street : smd2gohl and smsgohl, street, full protocol, side by side (the primary reading)
#   run_rows.sh more   : smsgohlsg (street; + session 52's limit with the 1.5 m radius) and smsgohml (lot; + the
#                        lot-only mirror ensemble), side by side
#   run_rows.sh lot2   : smd2gohml (lot; the control under the lot-only mirror ensemble) and smd2gohlsg (street;
#                        the control + the limit with the 1.5 m radius, addendum 73), side by side
#   run_rows.sh pair2  : the seed-1012 pair (train_c.sh, addendum 74): smc2gohl and smscgohl, then smc2gohlsg and
#                        smscgohlsg, street, two at a time
source docs/results/hold_box_2026-12-24/common.sh
stack='{"decoding": "steer_mean", "pedestrian_guard": "arc_resume", "pedestrian_guard_unstall_steps": 10,
  "pedestrian_guard_lookahead_m": 2.0, "obstacle_brake": true, "park_hold": true}'
slow='{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3,
  "obstacle_slow_goal_radius_m": 1.5}'
net() { [ -d /tmp/pf_$1 ] || cp -r /tmp/pf_$2/checkpoints/last/pretrained_model /tmp/pf_$1; }
net md2 mad2; net ms mas
[ -d /tmp/pf_mac2 ] && net mc2 mac2 && net msc masc
case $1 in
  street)
    copy_with smd2gohl md2 "$stack"; copy_with smsgohl ms "$stack"
    bench smd2gohl parallel & bench smsgohl parallel & wait ;;
  more)
    copy_with smsgohlsg smsgohl "$slow"; copy_with smsgohml smsgohl '{"mirror_ensemble": true}'
    bench smsgohlsg parallel & bench smsgohml perpendicular & wait ;;
  lot2)
    copy_with smd2gohml smd2gohl '{"mirror_ensemble": true}'; copy_with smd2gohlsg smd2gohl "$slow"
    bench smd2gohml perpendicular & bench smd2gohlsg parallel & wait ;;
  pair2)
    copy_with smc2gohl mc2 "$stack"; copy_with smscgohl msc "$stack"
    copy_with smc2gohlsg smc2gohl "$slow"; copy_with smscgohlsg smscgohl "$slow"
    bench smc2gohl parallel & bench smscgohl parallel & wait
    bench smc2gohlsg parallel & bench smscgohlsg parallel & wait ;;
  *) echo "usage: run_rows.sh street|more|lot2|pair2" >&2; exit 2 ;;
esac
