# vpsc-foxglove-bridge: the Foxglove WebSocket protocol for live viewing (docs/foxglove.md). Read-only: it
# writes no graph topic except its own component status. Paths are relative to this file; --pair / --scene /
# --address / --port override them.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
address: 127.0.0.1          # IPv4 to listen on: 127.0.0.1 this host only, 0.0.0.0 every interface (open TCP port in the firewall)
port: 8765                  # TCP; Foxglove's "Open connection" -> ws://ADDRESS:PORT
max_clients: 16             # clients at once (at least 8); one more is refused with a close reason
client_queue_mib: 8         # a client's send queue at most (MiB); beyond it it loses frames, images first, newest kept
client_max_delay_ms: 500    # a frame that waited longer for a slow client is not sent (the server's JSON and latched values excepted)
max_client_frame_kib: 64    # a bigger frame from a client gets a status error, 16 times bigger closes it (clients send small JSON)
time_rate_hz: 10            # the time capability's frames per second (wall clock)
derived:                    # the derived Foxglove channels (3D, image, log panels)
  jpeg_quality: 80          # the camera image's JPEG quality, 1-100
  max_image_rate_hz: 15     # JPEG-compress the camera image at most this often (0: every image)
  max_scene_rate_hz: 20     # refresh capsules, rays and viewpoints at most this often (0: every input)
