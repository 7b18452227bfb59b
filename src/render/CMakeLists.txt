# hdrvr_render: volume, derived fields, transfer functions, CPU reference renderer (issue 4).
