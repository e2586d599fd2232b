# ldc1614_reader: TI LDC1614 inductance-to-digital converter -> /inductance.
# Units are SI (F, H, Hz, s). Chip timing settings left at 0 are derived from sample_rate_hz and
# the number of channels (highest resolution that still meets the rate); an unreachable rate is
# refused at start-up with the datasheet limit it breaks.
ldc1614_reader:
  ros__parameters:
    backend: sim                  # sim (register-level emulated chip) | i2c (/dev/i2c-N)
    i2c_bus: 1                    # /dev/i2c-1 (e.g. Raspberry Pi header pins 3/5)
    i2c_address: 42               # 0x2A with ADDR low, 43 = 0x2B with ADDR high
    i2c_timeout_s: 0.05           # kernel timeout of one transfer [s]
    # One entry per active channel, ch0..chN-1 (1 channel = continuous mode, 2-4 = autoscan).
    channel_names: [muscle_1, muscle_2]
    tank_capacitance_f: [3.9e-10, 3.9e-10]     # seed Smart Braid tanks: 390 pF [F]
    parasitic_capacitance_f: 4.0e-12            # sensor pin + wiring [F]
    inductance_min_h: [2.0e-6, 2.0e-6]          # seed braid: 2.96 uH extended [H]
    inductance_max_h: [8.0e-6, 8.0e-6]          # seed braid: 6.88 uH contracted [H]
    quality_factor: 100.0         # tank Q (Eq 3.7); sets the minimum SETTLECOUNT
    sample_rate_hz: 1000.0        # the seed sensed at 1 kHz [Hz]
    rcount: 0                     # 0 = derive (highest meeting sample_rate_hz)
    settlecount: 0                # 0 = minimum for quality_factor
    fin_divider: 0                # 0 = derive
    fref_divider: 0               # 0 = derive
    idrive: -1                    # -1 = chip auto-calibration (INIT_IDRIVE, reported)
    reference_clock: internal     # internal (43.4 MHz typ.) | external (CLKIN)
    reference_clock_hz: 43.4e6    # [Hz]
    deglitch: auto                # auto | 1MHz | 3.3MHz | 10MHz | 33MHz
    frame_id: ldc1614
    # sim backend only: fixed coil inductances when no plant_sim publishes /sim/coil_inductance.
    sim_inductance_h: [4.5e-6, 4.5e-6]         # <= 0 or NaN = open coil [H]
    sim_noise_rms_h: 0.24e-9      # seed: 0.24 nH RMS [H]
    sim_series_resistance_ohm: 0.3
    sim_seed: 0
    diagnostics_period_s: 1.0     # [s]
    retry_max_s: 1.0              # longest backoff after a bus fault [s]
