"""Real SocketCAN in a qemu VM (make test-vcan, docs/vcan.md): host/ and guest/."""
