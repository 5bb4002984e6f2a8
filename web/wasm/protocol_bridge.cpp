#include "protocol_bridge.hpp"

namespace hooke::web {
void register_protocol_bindings() {}
}  // namespace hooke::web
