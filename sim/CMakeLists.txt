# Physical models and integrators. Eigen only: no OpenCV, Asio, spdlog or clocks.
hilstation_library(sim Eigen3::Eigen)
