# Physical models and integrators, one folder per testbed. Eigen only: no OpenCV, Asio, spdlog or
# clocks.
hilstation_library(sim/common Eigen3::Eigen)
hilstation_library(sim/attitude hilstation_sim_common)
hilstation_library(sim/safe hilstation_sim_common)
hilstation_library(sim/orbit hilstation_sim_common)
