# stewartd on the paper's rig with real CiA 402 drives on can0 (run by systemd: systemd/stewartd.service).
#   stewartd --config /etc/stewartd/stewartd-canopen.yaml --check-config
rig: rigs/paper-rig.yaml

hal:
  backend: canopen

canopen:
  interface: can0
  bitrate: 1000000
  master_node_id: 127
  master_heartbeat_ms: 20
  drive_heartbeat_ms: 20
  heartbeat_timeout_ms: 100
  drive_consumer_timeout_ms: 100  # the drives quick-stop by themselves if stewartd dies
  sdo_timeout_ms: 50
  sdo_retries: 2
  boot_timeout_ms: 3000
  enable_timeout_ms: 500
  tpdo_missing_cycles: 5
  counts_per_revolution: 131072   # set from the drives' data sheet
  lead: 0.01                      # [m/rev]
  offset: 1.425                   # leg length at 0 counts [m]; calibrate per drive below if needed
  # Written to every drive at start-up and read back (docs/canopen.md, "Drive objects"); a value the
  # drive does not take refuses the start with the drive, the object and both values.
  drive_objects:
    abort_connection: fault         # 0x6007: master heartbeat lost -> fault reaction on the quick-stop ramp
    error_behaviour: no_change      # 0x1029:1: stay operational, so the master still sees the drive
    quick_stop_option: 6            # 0x605A: quick-stop ramp, then hold in quick stop active
    fault_reaction_option: 2        # 0x605E: quick-stop ramp, then fault (brake at rest)
    # quick_stop_deceleration: 0.6  # [m/s^2] 0x6085; default: limits.acceleration of the rig file
    # profile_deceleration: 0.3     # [m/s^2] 0x6084; default: half of it
    following_error_window: 0.02    # [m] 0x6065
    following_error_timeout_ms: 20  # 0x6066
    position_limit_margin: 0.0005   # [m] 0x607D: the stroke minus this at both ends (below planner.stroke_margin)
    # max_velocity: 0.24            # [m/s] 0x607F / 0x6080; default: 1.2 x limits.velocity
  # What 0x6064 means at start-up (docs/canopen.md, "Position reference"). Absolute encoders: the six
  # lengths are checked (stroke, FK, workspace) before anything can be enabled. Incremental encoders:
  # enable is refused until `stewartctl home-drives` has run CiA 402 homing on every drive.
  position_reference:
    encoder: absolute
    # encoder: incremental
    # homing:
    #   method: 19                  # 0x6098: 19 positive home switch edge (3: + index pulse), 17 / 1 negative
    #                               #   limit switch (+ index), 37 current position
    #   switch_speed: 0.02          # [m/s] 0x6099:1
    #   zero_speed: 0.005           # [m/s] 0x6099:2
    #   acceleration: 0.1           # [m/s^2] 0x609A
    #   home_position: 1.55         # [m] leg length at the switch edge / index pulse (per leg: drives[i].home_position)
    #   timeout_s: 60
    #   sequence: together          # together | one_at_a_time
  # 0x1018 of the drives, checked before anything is written (`stewartd --check-config --probe-bus` prints
  # what the bus reports). Set it from the drives' EDS; per leg, `serial:` catches swapped node ids.
  # identity: {vendor_id: 0x00000000, product_code: 0x00000000}
  # sdo:                            # drive-specific writes, typed, read back (verify: false to skip that)
  #   - {index: 0x2010, sub: 0, type: u16, value: 300}
  drives:
    - {node_id: 1}
    - {node_id: 2}
    - {node_id: 3}
    - {node_id: 4}
    - {node_id: 5}
    - {node_id: 6}

supervision:                      # hal/supervision_config.hpp; stroke and velocity from the rig file
  following_error_limit_mm: 5     # host side |commanded - actual| per leg ...
  following_error_time_ms: 20     # ... for this long: quick stop
  stroke_margin_mm: 0.5           # commands outside the stroke minus this never reach the bus
  velocity_tolerance: 1.2         # a command step above 1.2 x limits.velocity never reaches the bus
  send_failure_cycles: 5          # consecutive cycles of refused frames: quick stop
  overrun_cycles: 5               # consecutive loop overruns: path stop
  enabled_at_start: hold          # a drive found enabled is held where it stands (refuse: start-up fails)
  emcy_warnings: [0x8110, 0x8120, 0x8140]  # CAN overrun, error passive, recovered from bus-off: path stop

daemon:
  socket: /run/stewartd/stewartd.sock
  socket_mode: "0660"
  period_ms: 2
  log_level: info
  stream_timeout_ms: 100
  enable_timeout_ms: 2000
  shutdown_timeout_ms: 10000
  home_duration_s: 0
  watchdog: true
  realtime:
    fifo_priority: 80
    lock_memory: true
    cpu: 1
    required: true                # a loop without SCHED_FIFO / mlockall / its CPU does not start here
  clients: {max: 16, max_line_bytes: 4096, requests_per_second: 2000, burst: 200}
