"""The Cortex-M0 emulator and what runs on it (make unit-m0, make firmware-m0)."""
