# Control laws and allocation, one folder per testbed. Pure functions of state and inputs: no I/O,
# no clocks, no logging.
hilstation_library(controllers/common hilstation_sim_common hilstation_protocol)
hilstation_library(controllers/rwa hilstation_controllers_common hilstation_sim_attitude)
hilstation_library(controllers/safe hilstation_controllers_common hilstation_sim_safe)
hilstation_library(controllers/formation hilstation_controllers_common hilstation_sim_orbit)
