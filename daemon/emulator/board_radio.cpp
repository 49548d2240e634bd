#include "daemon/emulator/board_radio.hpp"

namespace hilstation::daemon {

std::mt19937_64 emulator_engine(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{seed & 0xFFFFFFFFu, seed >> 32, stream};
  return std::mt19937_64(sequence);
}

}  // namespace hilstation::daemon
