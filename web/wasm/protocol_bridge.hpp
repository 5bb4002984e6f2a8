#pragma once
/// Binds hooke::Controller (core/include/hooke/controller.hpp: the protocol's state machine, the same
/// one hooke-server runs) so the browser worker speaks docs/protocol.md by calling the same code.
namespace hooke::web {
/// Register the Controller class with embind (called from EMSCRIPTEN_BINDINGS in bindings.cpp).
void register_protocol_bindings();
}  // namespace hooke::web
