# drivers: protocol codecs and Linux transports of the real devices.
