# stewartd on the virtual rig: the paper's platform with six simulated CiA 402 drives behind the same
# CANopen master as on the real rig. The default for a new user and for the tests:
#   build/src/daemon/stewartd --config config/stewartd-virtual.yaml
# The drives sit on vcan0 when that interface exists here, otherwise on an in-process bus.
rig: rigs/paper-rig.yaml

hal:
  backend: virtual                # virtual | canopen

canopen:
  interface: vcan0                # used only when it exists; else the in-process bus
  bitrate: 1000000
  master_node_id: 127
  master_heartbeat_ms: 20
  drive_heartbeat_ms: 20
  # Heartbeat time-outs: the rig uses 100 ms (config/stewartd-canopen.yaml). Here the simulated drives
  # are stepped by the loop thread of a process without SCHED_FIFO on a shared developer machine, where
  # the scheduler stalls a thread for 100-150 ms now and then; 500 ms keeps such a stall from faulting
  # all six drives. A dead daemon still stops the drives, after 0.5 s.
  heartbeat_timeout_ms: 500
  drive_consumer_timeout_ms: 500
  sdo_timeout_ms: 50
  enable_timeout_ms: 500
  tpdo_missing_cycles: 5
  counts_per_revolution: 131072
  lead: 0.01                      # [m/rev]
  offset: 1.425                   # leg length at 0 counts [m] (= stroke_min)
  drives:
    - {node_id: 1}
    - {node_id: 2}
    - {node_id: 3}
    - {node_id: 4}
    - {node_id: 5}
    - {node_id: 6}

simulation:                       # the simulated drives (hal/virtual/simulation_config.hpp)
  natural_frequency: 60           # [rad/s]
  damping: 1.0
  max_velocity: 0.25              # [m/s], a little above the planner's 0.2
  max_acceleration: 1.0           # [m/s^2], above the planner's 0.6
  following_error_limit: 0.02     # [m]
  initial_length: 1.7625          # [m] mid-stroke: the platform starts near its neutral pose

supervision:                      # hal/supervision_config.hpp; stroke and velocity from the rig file
  following_error_limit_mm: 10    # the simulated servo lags 2*zeta*v/omega = 6.7 mm at 0.2 m/s
  following_error_time_ms: 20
  stroke_margin_mm: 0.5
  velocity_tolerance: 1.2
  send_failure_cycles: 5
  overrun_cycles: 250             # 500 ms of overruns in a row: a shared test machine (no SCHED_FIFO,
                                  # sanitizer builds) stalls that long; a rig config keeps this short
  enabled_at_start: hold
  emcy_warnings: [0x8110, 0x8120, 0x8140]

daemon:
  socket: /tmp/stewartd.sock      # a user's daemon; systemd uses /run/stewartd/stewartd.sock
  socket_mode: "0660"
  period_ms: 2
  log_level: info
  stream_timeout_ms: 100
  enable_timeout_ms: 2000
  shutdown_timeout_ms: 10000
  home_duration_s: 0              # as fast as the limits allow
  watchdog: true
  realtime:                       # each setting only warns when this machine refuses it
    fifo_priority: 0              # no SCHED_FIFO for an unprivileged developer run
    lock_memory: false
    cpu: -1
  clients: {max: 16, max_line_bytes: 4096, requests_per_second: 2000, burst: 200}

inputs:
  udp:                            # motion software on this machine (docs/inputs.md)
    enabled: false                # tools/run-demo.sh turns it on for its last part
    bind: 127.0.0.1
    port: 4123
    allow: [127.0.0.1]
    max_rate_hz: 1000
    engage_park: false
    format: axis                  # 16-bit big-endian binary string "S" + 6 values + "\n"
    axis:
      encoding: u16
      byte_order: big
      header: "S"
      trailer: "\n"
      axes:
        - {axis: surge, min: -0.08, max: 0.08}   # [m]
        - {axis: sway,  min: -0.08, max: 0.08}
        - {axis: heave, min: -0.05, max: 0.05}
        - {axis: roll,  min: -5, max: 5}         # [deg]
        - {axis: pitch, min: -5, max: 5}
        - {axis: yaw,   min: -5, max: 5}
