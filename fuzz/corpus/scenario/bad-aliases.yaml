x: &t {length: 0.229, hitch_offset: 0.048}
vehicle: {trailers: [*t, *t, *t]}
