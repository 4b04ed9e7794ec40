# vpsc-console: the operator console in a browser over HTTPS (docs/components/console.md): the arm camera's
# live view, the status overlay, hand input from keyboard and mouse, a gamepad or a VR controller. Paths are
# relative to this file; --pair / --address / --port / --tls-cert / --tls-key / --token-file override them.
pair: ../pairs/ur5_sawyer.yaml
address: 127.0.0.1          # IPv4 to listen on: 127.0.0.1 this host only, 0.0.0.0 every interface (open TCP port in the firewall)
port: 8443                  # TCP; the browser opens https://HOST:PORT/?token=... (printed at start)
max_clients: 8              # browser tabs at once (one controls, the others view); one more is refused
status_rate_hz: 10          # the status message to every client (newest wins)
max_text_frame_bytes: 4096  # a bigger JSON message from a client is refused (oversized_text)
max_packet_rate_hz: 250     # operator-input packets a second from the controlling client; more are refused (rate)
restart_after_s: 1.0        # a packet stream silent this long may restart at any sequence number
max_packet_delay_ms: 100    # a packet delivered this much later than the stream's quickest is refused (late)
jpeg_quality: 80            # the camera frames' JPEG quality, 1-100
max_frame_rate_hz: 30       # JPEG-encode the newest camera image at most this often (0: every image)
ping_interval_s: 5          # WebSocket ping to every client this often ...
pong_timeout_s: 10          # ... a client silent this long after one is closed (its control ends)
# The HTTPS certificate and key (launch-scripts/security.sh tls --dir DIR --hosts ...); demo.sh --console
# and solver-host.sh --console give them with --tls-cert / --tls-key.
#   tls_certificate: /path/to/DIR/tls/console.pem
#   tls_private_key: /path/to/DIR/tls/console.key.pem
# The access token kept in a file (0600) so that it survives restarts; without it a new one at every start.
#   token_file: /path/to/console.token
