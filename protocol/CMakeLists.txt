# Wire format: framing, CRC, messages. Standard library (and header-only Boost.CRC) only, no I/O.
hilstation_library(protocol Boost::headers)
