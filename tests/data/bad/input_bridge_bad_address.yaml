# vpsc-input-bridge: operator-input UDP packets from the input PC -> vpsc/operator_input
# (docs/components/input-bridge.md#vpsc-input-bridge).
listen_address: 10.0.0.300
port: 7870                # UDP (allow it through the solver host's firewall)
restart_after_s: 1.0      # a sender silent this long may start again at any sequence number (a restart)
silence_warning_s: 0.5    # no valid packet for this long: the status turns WARN (the mapper holds by itself)
