# One scan of an inductance-to-digital converter (TI LDC1614): all active channels, read in one
# pass. Arrays are parallel: index i of every array describes channel channel_names[i].

# stamp = acquisition time of the scan (when the conversion results were read from the chip).
std_msgs/Header header

# Channel names, e.g. "muscle_1" (the actuator whose Smart Braid or coil is on this channel).
string[] channel_names

# Raw 28-bit conversion result DATA[27:0] per channel (0x0000000 = under-range,
# 0xFFFFFFF = over-range, also what an open coil reads).
uint32[] data_codes

# Sensor (tank) oscillation frequency in Hz: FIN_DIVIDER * f_REF * DATA / 2^28.
float64[] frequency_hz

# Coil inductance in H: 1 / ((2 pi f)^2 C), C = tank capacitor + parasitic capacitance.
# NaN when the channel has no valid conversion.
float64[] inductance_h

# Conversion error flags per channel, bit field:
uint8 ERROR_UNDER_RANGE = 1
uint8 ERROR_OVER_RANGE = 2
uint8 ERROR_WATCHDOG = 4
uint8 ERROR_AMPLITUDE = 8
uint8[] error_flags

# Scan counter, incremented by one per published scan (a gap means a lost scan).
uint32 sequence
