# vpsc-input-bridge: operator-input UDP packets from the input PC -> vpsc/operator_input
# (docs/components/input-bridge.md#vpsc-input-bridge).
listen_address: 0.0.0.0   # the IPv4 address of the interface the input PC sends to (0.0.0.0: every interface)
port: 7870                # UDP (allow it through the solver host's firewall)
restart_after_s: 1.0      # a sender silent this long may restart at any sequence number (sooner: 3 consecutive ones)
silence_warning_s: 0.5    # no valid packet for this long: the status turns WARN (the mapper holds by itself)
