# Control laws and allocation. Pure functions of state and inputs: no I/O, no clocks, no logging.
hilstation_library(controllers hilstation_sim hilstation_protocol)
