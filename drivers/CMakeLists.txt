# Byte transports (libserialport, termios pty, loopback) on Boost.Asio, board clients, link stats.
hilstation_library(drivers hilstation_protocol hilstation_timing Boost::headers
                   PkgConfig::libserialport spdlog::spdlog Threads::Threads)
