#pragma once
// Readiness and stop notices to systemd (sd_notify's datagram protocol, without libsystemd):
// hilstation@.service is Type=notify, so `systemctl start` returns once the board is armed and
// the loop is about to run, and fails when the session cannot get there (no radio, a refused
// handshake). Outside a service (no NOTIFY_SOCKET) it does nothing.

#include <string_view>

namespace hilstation::daemon {

// Sends `state` (e.g. "READY=1\nSTATUS=running") to $NOTIFY_SOCKET, a socket path or an abstract
// name starting with '@'. Returns false when there is no socket or the send fails; never throws.
bool notify_service_manager(std::string_view state) noexcept;

}  // namespace hilstation::daemon
