# stewartd: the daemon (loop thread, command server, telemetry, systemd glue, main).
