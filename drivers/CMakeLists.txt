# Byte transports (libserialport, termios pty, loopback) on Boost.Asio, board clients, link stats.
hilstation_library(drivers hilstation_protocol Boost::headers PkgConfig::libserialport spdlog::spdlog
                   Threads::Threads)
