# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Scripted VM session (tools/vcan-vm/rig-shell.sh --build-dir build --script tools/vcan-vm/examples/daemon-capture.sh):
# runs stewartd with the canopen backend on vcan0 while `candump -l` captures the bus, then prints the
# head of the capture. Without simulated drives on the bus the daemon stops at "no boot-up message";
# start `stewart-drivesim -i vcan0` first (in the background) to see a full boot.
set -e
sed 's/interface: can0/interface: vcan0/' config/stewartd-canopen.yaml > config/vm-vcan.yaml
(cd /tmp && exec candump -l vcan0) &
capture=$!
sleep 0.3
timeout -s INT "${STEWARTD_SECONDS:-20}" stewartd -c config/vm-vcan.yaml --socket /tmp/stewartd.sock 2>&1 | tail -6 || true
sleep 0.5
kill $capture
sleep 0.2
echo "capture: $(cat /tmp/candump-*.log | wc -l) frames"
head -8 /tmp/candump-*.log
