#pragma once
// Temporary files that a signal must not leave behind.
//
// Every writer that replaces a file by renaming a hidden temporary over it (io::AtomicFile for
// images and volumes, the grid cache's GridFileWriter) registers the temporary here while it
// exists. The first registration installs SIGINT and SIGTERM handlers that remove every live
// temporary and then let the signal do what it did before (the previous handler, or death).
// One registry serves both writers, so neither handler has to chain to the other.

#include <string>

namespace leapcast {

// Registers `path` before the file is created (so a signal between the two cannot leave it);
// returns the slot to release, or -1 when the path is too long or every slot is taken (the file
// is still written, only not removed on a signal).
int register_temp(const std::string& path);

// Forgets a slot from register_temp (-1 is ignored): after the rename, or after removing it.
void unregister_temp(int slot);

// Removes every live temporary. Async-signal-safe: for handlers of fatal signals that end the
// process themselves (the grid cache's SIGBUS handler).
void remove_live_temps() noexcept;

}  // namespace leapcast
