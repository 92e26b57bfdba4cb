# stewartd with the canopen backend on vcan0, against `stewart-drivesim` (six simulated CiA 402 drives)
# as a separate process: a rig on a kernel CAN bus. Used by tests/vcan/test_daemon_vcan (in the CAN VM)
# and by `tools/vcan-vm/rig-shell.sh --rig`. Both processes read this file:
#   stewart-drivesim -c tests/vcan/stewartd-vcan.yaml -q &
#   stewartd -c tests/vcan/stewartd-vcan.yaml
# Same rig and protocol settings as config/stewartd-canopen.yaml; only the time-outs are generous, because
# the VM emulates its CPUs (TCG) and stalls a process for tens of milliseconds now and then.
rig: ../../config/rigs/paper-rig.yaml

hal:
  backend: canopen

canopen:
  interface: vcan0
  bitrate: 1000000
  master_node_id: 127
  master_heartbeat_ms: 20
  drive_heartbeat_ms: 20
  heartbeat_timeout_ms: 2000
  drive_consumer_timeout_ms: 2000
  sdo_timeout_ms: 500
  sdo_retries: 2
  boot_timeout_ms: 5000
  enable_timeout_ms: 3000
  tpdo_missing_cycles: 500
  counts_per_revolution: 131072
  lead: 0.01                      # [m/rev]
  offset: 1.425                   # leg length at 0 counts [m]
  drive_objects:
    abort_connection: fault         # 0x6007: master heartbeat lost -> fault reaction on the quick-stop ramp
    error_behaviour: no_change      # 0x1029:1
    quick_stop_option: 6            # 0x605A
    fault_reaction_option: 2        # 0x605E
    following_error_window: 0.05    # [m] 0x6065; generous: the drives' thread may stall under emulation
    following_error_timeout_ms: 20  # 0x6066
    position_limit_margin: 0.0005   # [m] 0x607D
  identity: {vendor_id: 0x00535457, product_code: 0x00000402}   # what stewart-drivesim reports
  drives:
    - {node_id: 1}
    - {node_id: 2}
    - {node_id: 3}
    - {node_id: 4}
    - {node_id: 5}
    - {node_id: 6}

simulation:                       # read by stewart-drivesim only
  natural_frequency: 60           # [rad/s]
  damping: 1.0
  max_velocity: 0.25              # [m/s]
  max_acceleration: 1.0           # [m/s^2]
  following_error_limit: 0.05     # [m]; generous: the drives' thread may stall under emulation
  initial_length: 1.7625          # [m] mid-stroke

supervision:                      # hal/supervision_config.hpp; the VM emulates its CPUs: overruns come in runs
  overrun_cycles: 100
  following_error_limit_mm: 50    # as generous as the simulated drives' own limit above
  following_error_time_ms: 100

daemon:
  socket: /tmp/stewartd-vcan.sock
  socket_mode: "0660"
  period_ms: 2
  log_level: info
  stream_timeout_ms: 300
  enable_timeout_ms: 10000
  shutdown_timeout_ms: 20000
  home_duration_s: 0
  watchdog: false
  realtime:
    fifo_priority: 0
    lock_memory: false
    # The loop thread (SYNC, RPDOs, heartbeat) pinned, as on the rig: vcan delivers each frame through the
    # input backlog of the CPU that sent it, so a sender that moves to the other CPU while the first one's
    # softirq is held up has its frames delivered out of order (a SYNC after an RPDO sent 13 ms later).
    cpu: 1
