"""The host half of the vcan VM test: builds and boots the VM, checks what came back."""
