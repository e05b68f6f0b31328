# System tests: the systemd units, the layer rules, and the two daemons against each other on a
# real vcan (HIL in lockstep, the fault suite, the real-time soak).
# systemd units: verify (ExecStart pointed at this build's binaries), security exposure <= 2.0,
# and the networkd files.
set(UNIT_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/check_units.sh)
set(UNIT_DIR ${PROJECT_SOURCE_DIR}/systemd)
add_test(NAME systemd_verify COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} ${PROJECT_BINARY_DIR}/bin verify)
add_test(NAME systemd_security COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} "" security)
add_test(NAME systemd_network COMMAND bash ${UNIT_CHECK} ${UNIT_DIR} "" network)
set_tests_properties(systemd_verify systemd_security systemd_network PROPERTIES TIMEOUT 60 LABELS system)

# docs/ within its budget: files, bytes, every PNG written by tools/plot/pngsave.py.
add_test(NAME docs_budget COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_budget.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_budget PROPERTIES TIMEOUT 60 LABELS system)

# docs/reference/config.md is what the loaders read today: every key read has a unit and meaning,
# every meaning a loader that reads it, and the file is the generator's output byte for byte.
if(TARGET stickslip)
  add_test(NAME config_reference COMMAND $<TARGET_FILE:stickslip> config reference --check
           ${PROJECT_SOURCE_DIR}/docs/reference/config.md)
  set_tests_properties(config_reference PROPERTIES TIMEOUT 60 LABELS system)
endif()

# The layers of docs/architecture.md: includes only go down, stickslipd links neither CVODE nor
# the rig library.
if(TARGET stickslipd)
  add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:stickslipd>)
  set_tests_properties(layers PROPERTIES TIMEOUT 60 LABELS system)
endif()

# `make demo`'s closing table (tools/demo_table.py) on summaries written by the test.
add_test(NAME demo_table COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_demo_table.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(demo_table PROPERTIES TIMEOUT 60 LABELS system)

# HIL and soak on a real vcan (tools/vcan-run: netns on a CAN kernel, else user-mode linux).
# The shipped config/stickslipd.toml and plant_sim.toml as they are, the thesis well and an
# artifact commissioned into the build tree once (fixture): `--well W --artifact DIR`, as a user
# brings up a well.
if(TARGET stickslip AND TARGET stickslipd AND TARGET plant_sim)
  set(DAEMON_TEST_DIR ${CMAKE_CURRENT_BINARY_DIR}/vcan)
  set(DAEMON_TEST_ARTIFACT ${STICKSLIP_DAEMON_TEST_ARTIFACT})
  set(TEST_WELL --well ${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml --artifact ${DAEMON_TEST_ARTIFACT})
  add_test(NAME daemon_commission
    COMMAND sh -c "test -f '${DAEMON_TEST_ARTIFACT}/reduced_model.toml' || '$<TARGET_FILE:stickslip>' commission '${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml' --out '${DAEMON_TEST_ARTIFACT}' --no-closed-loop")
  set_tests_properties(daemon_commission PROPERTIES FIXTURES_SETUP daemon_artifact TIMEOUT 900 LABELS daemon)
  # `stickslip up` on the fixture's artifact: up (ACTIVE on the well's law, cured within 2 T1: the
  # fixture has no closed-loop record), then Ctrl-C: nothing left running, telemetry complete.
  add_test(NAME daemon_up COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_up.sh $<TARGET_FILE:stickslip>
           ${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml ${DAEMON_TEST_ARTIFACT} ${DAEMON_TEST_DIR}/up)
  set_tests_properties(daemon_up PROPERTIES FIXTURES_REQUIRED daemon_artifact RUN_SERIAL TRUE
                       TIMEOUT 300 LABELS daemon)
  # ... and on a well commissioning refuses: it says so and runs the law stickslipd ships without
  # a model (stickslipd --no-model).
  add_test(NAME daemon_up_refused COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_up_refused.sh
           $<TARGET_FILE:stickslip> ${PROJECT_SOURCE_DIR} ${DAEMON_TEST_DIR}/up-refused)
  set_tests_properties(daemon_up_refused PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 LABELS daemon)
  # docs/tutorial.md's command lines as written, in a scratch directory (the soak shortened to
  # 60 s, as the page says); fails when a figure the page shows moves beyond its tolerance.
  add_test(NAME tutorial COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tutorial.py ${PROJECT_SOURCE_DIR}
           ${PROJECT_BINARY_DIR} --max-duration 60)
  set_tests_properties(tutorial PROPERTIES RUN_SERIAL TRUE TIMEOUT 900 LABELS daemon)
  # The two lockstep runs are not RUN_SERIAL: they do not depend on the machine's speed (the
  # plant waits for each tick, no solve is cut on time) and use ~0.4 of a core (15 s of CPU in a
  # 40 s run, 12-21), so other tests run beside them; the real-time ones below stay RUN_SERIAL,
  # and ctest starts nothing beside those.
  # Lockstep HIL: SoftSpeed and NMPC through the 7 -> 10 step; fails on a setpoint outside the
  # limits or a bit-speed trace further than the tolerance (0.05 rad/s) from the in-process
  # eval, with no KPI fallback: in lockstep no solve is cut short, so the two differ only by the
  # bus's quantisation (0.0015 / 0.0026 rad/s measured, 12-16). It also fails if one of the
  # daemon's solver allocations fell back to the system heap, or its NMPC's arenas served none.
  add_test(NAME daemon_hil_lockstep
    COMMAND $<TARGET_FILE:stickslip> hil ${PROJECT_SOURCE_DIR}/config/scenarios/step-7-10.toml
            --controller softspeed,nmpc --trace-only ${TEST_WELL}
            --out ${DAEMON_TEST_DIR}/hil --bin-dir ${PROJECT_BINARY_DIR}/bin --no-plots --timeout 300)
  set_tests_properties(daemon_hil_lockstep PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 600
    LABELS "daemon;vcan" SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # Lockstep HIL with a 40 ms rig delay (20 ms sensor, 20 ms actuation), NMPC through the cure:
  # the goal (issue 21) is a cure within 1.5 s with the delay compensated, and the bit-speed trace
  # within 0.05 rad/s of eval run with the same delays. Without the compensation the cure takes
  # 2.00 s (eval, thesis preset commissioned 12-20) and this test fails.
  add_test(NAME daemon_hil_lockstep_delay
    COMMAND $<TARGET_FILE:stickslip> hil ${PROJECT_SOURCE_DIR}/config/scenarios/cure.toml
            --controller nmpc --delay 40 --max-settle 1.5 --trace-only
            ${TEST_WELL}
            --out ${DAEMON_TEST_DIR}/hil-delay --bin-dir ${PROJECT_BINARY_DIR}/bin --no-plots --timeout 300)
  set_tests_properties(daemon_hil_lockstep_delay PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 600
    LABELS "daemon;vcan" SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # Model error in the HIL (issue 32): plant_sim runs the thesis string 30 % longer with its
  # torque sensor reading 5 % of the steady torque high (--model-error), stickslipd the model
  # commissioned for the well as it is written, NMPC and impedance through the cure, lockstep.
  # Fails unless each bit-speed trace is within 0.05 rad/s of eval's on the same changed plant
  # (eval's trace on the right plant is 11.8 rad/s from it: a plant_sim that dropped the option
  # would fail), and on any setpoint outside the bounds or the slew. The cure's goal on this
  # plant (1.5 x the nominal cure, no slower than the tuned baseline) is the model-error table's
  # (docs/eval/model-error.md, not met on length), not this test's.
  add_test(NAME daemon_hil_model_error
    COMMAND $<TARGET_FILE:stickslip> hil ${PROJECT_SOURCE_DIR}/config/scenarios/cure.toml
            --controller nmpc,impedance --model-error length=1.3,sensor_bias=0.05 --trace-only
            ${TEST_WELL}
            --out ${DAEMON_TEST_DIR}/hil-model-error --bin-dir ${PROJECT_BINARY_DIR}/bin --no-plots --timeout 300)
  set_tests_properties(daemon_hil_model_error PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 600
    LABELS "daemon;vcan" SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # Drilling as it happens (issue 32), lockstep, NMPC on the thesis bank (1204 / 1400 m, the
  # daemon_model_bank fixture): config/scenarios/drilling.toml cures at 7 rad/s, then drills
  # 1204 -> ~1387 m at 30 m/h x 400 with a connection every 30 m (law disabled, top drive
  # stopped 5 s, law enabled 3 s after it turns again). Fails on the cure before the first
  # connection settling later than 1.5 s, any speed-guard trip (the connections are the
  # driller's: the guard is not armed with the law disabled), a setpoint while not engaged or
  # outside the bounds or the slew, and (check_drilling.sh) unless the panel reported the bit
  # past 1380 m and the model in use at the end is the 1400 m member.
  add_test(NAME daemon_hil_drilling
    COMMAND sh -c "'$<TARGET_FILE:stickslip>' hil '${PROJECT_SOURCE_DIR}/config/scenarios/drilling.toml' --controller nmpc --no-compare --max-settle 1.5 --well '${PROJECT_SOURCE_DIR}/config/thesis-1200m.toml' --artifact '${PROJECT_BINARY_DIR}/tests/daemon/model_bank' --out '${DAEMON_TEST_DIR}/hil-drilling' --bin-dir '${PROJECT_BINARY_DIR}/bin' --no-plots --timeout 300 && '${CMAKE_CURRENT_SOURCE_DIR}/check_drilling.sh' '${DAEMON_TEST_DIR}/hil-drilling/runs/drilling_nmpc/telemetry.csv'")
  set_tests_properties(daemon_hil_drilling PROPERTIES FIXTURES_REQUIRED model_bank TIMEOUT 600
    LABELS "daemon;vcan" SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # The speed guard (issue 31), lockstep: the NMPC's every plan forced to 0 rad/s (stall) or to
  # omega_max (runaway) from 1 s after it engaged (stickslipd --inject-solver). Each passes only
  # if stickslipd hands over to the baseline law (FALLBACK, [controller] baseline) after the
  # top-drive speed (plant_sim's truth) has been past its bound for more than 1 s and within
  # 1 s plus one control period of the condition's start, and the baseline brings the speed back
  # inside the bounds before the 7 s run ends. Every other HIL and soak run fails on any trip.
  foreach(kind stall runaway)
    add_test(NAME daemon_hil_guard_${kind}
      COMMAND $<TARGET_FILE:stickslip> hil ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/guard.toml
              --controller nmpc --no-compare --inject-solver ${kind}@+1 --expect-guard ${kind}
              ${TEST_WELL}
              --out ${DAEMON_TEST_DIR}/hil-guard-${kind} --bin-dir ${PROJECT_BINARY_DIR}/bin --no-plots --timeout 120)
    set_tests_properties(daemon_hil_guard_${kind} PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 300
      LABELS "daemon;vcan" SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  endforeach()
  # Real-time HIL (issue 21), NMPC, inside user-mode linux: the cure (on at 10 s, 8 s after it)
  # and the 7 -> 10 step (at 2 s, 8 s after it), scenarios cut short to keep the test at ~1.5
  # minutes. Fails on an engaged tick without a setpoint, a setpoint outside the bounds or the
  # slew, a settle later than the goal of 1.5 s (measured with plant_sim's causal loop, 10 ms of
  # loop delay: 1.14-1.17 s in 9 of 10 runs on a loaded host, one never, docs/daemon.md
  # "Real-time HIL"), and a bit-speed trace further than 0.05 rad/s from eval given the loop
  # delay and tick phase the run measured (0.006-0.049 rad/s in 6 of those runs, 0.08 in 3;
  # 0.003-0.010 in 4 of 4 since stickslipd low-passes the status age). A run with more than 10
  # solver misses (normal runs: 0-4; the host at its worst: 35 and 51) has only its settle and
  # trace verdicts excused, and the test then exits 77 (skipped) if nothing else failed: a busy
  # host says nothing about timing, but the guarantees are checked on every run.
  add_test(NAME daemon_hil_realtime
    COMMAND $<TARGET_FILE:stickslip> hil ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/cure-short.toml
            ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/step-7-10-short.toml
            --controller nmpc --realtime --compare-lockstep --tolerance 0.05
            --max-settle 1.5 --excuse-misses 10 ${TEST_WELL}
            --out ${DAEMON_TEST_DIR}/hil-rt --bin-dir ${PROJECT_BINARY_DIR}/bin --no-plots --timeout 120)
  set_tests_properties(daemon_hil_realtime PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 400
    LABELS "daemon;vcan" RUN_SERIAL TRUE SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # Fault tests (issue 7) on a real vcan: plant-side bus faults in lockstep, then link down/up,
  # cangen floods and SIGKILL/restart of both processes in real time; every fault's reaction,
  # detection and recovery against its expectation, and the setpoint invariant on the bus.
  add_test(NAME daemon_faults
    COMMAND $<TARGET_FILE:stickslip> faults ${TEST_WELL}
            --out ${DAEMON_TEST_DIR}/faults --bin-dir ${PROJECT_BINARY_DIR}/bin --timeout 400)
  set_tests_properties(daemon_faults PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 480
    LABELS "daemon;vcan;faults" RUN_SERIAL TRUE SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
  # Real-time soak, NMPC at the default 50 Hz for 2 minutes of the soak's cycle (two 60 s cycles
  # of the driller panel: law disabled and stick-slip, enabled and cured; targets 7 -> 10 -> 15 ->
  # 5 -> 7; WOB +30 %). Fails on a safety guarantee whatever the machine did: an engaged tick
  # without a setpoint, a setpoint in STANDBY or FAULT, a FAULT not explained by plant_sim going
  # silent on the bus; on an episode not settled within 4 s of plant time (docs/daemon.md "Soak"
  # for the measured spread); on any solver failure (a refused answer: 0 in every run measured).
  # Deadline misses are reported, not judged, here (--max-misses -1): tests assert behaviour, not
  # speed, and this one runs inside user-mode linux on whatever machine runs ctest. The goal is no
  # miss; `stickslip soak` judges it by default (--max-misses 0) in the long run on a quiet machine
  # (docs/daemon.md "Real time (UML) and the soak": not met in UML on this shared host, 1 and 2
  # misses in 6000 ticks measured). Until 12-20 this test allowed 60 misses, a limit that was not
  # the goal. The guarantees above, the cures and the solver failures are judged as ever; a run
  # on a loaded machine (after waiting for the tests before it to fade) or with a stalled VM
  # (plant_sim's p99.9 lateness over 50 ms) excuses late episodes that had the machine's misses in
  # them, never the guarantees or an episode the solver drove without a miss.
  # SCHED_FIFO as a rig would run it: user-mode linux is one virtual CPU shared with plant_sim's
  # integration and candump, and at normal priority the solver thread waits behind them (20
  # misses in 6000 ticks, measured).
  add_test(NAME daemon_soak_short
    COMMAND $<TARGET_FILE:stickslip> soak --duration 120 --controller nmpc --max-misses -1
            --max-solver-failures 0 --max-cure 4 --skip-if-loaded --wait-for-idle 120 --skip-if-stalled 50 --fifo 40
            ${TEST_WELL} --out ${DAEMON_TEST_DIR}/soak
            --bin-dir ${PROJECT_BINARY_DIR}/bin)
  set_tests_properties(daemon_soak_short PROPERTIES FIXTURES_REQUIRED daemon_artifact TIMEOUT 600
    LABELS "daemon;vcan;soak" RUN_SERIAL TRUE SKIP_RETURN_CODE 77 ENVIRONMENT "${STICKSLIP_VCAN_TEST_ENV}")
endif()
