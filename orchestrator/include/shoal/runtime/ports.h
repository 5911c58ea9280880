/* Shoal's udpm port map (docs/PROTOCOL.md, "Ports"), for C99 and C++17 alike:
 * the bus (bus.hpp) and the C controller example include this one definition.
 *
 *   base+0  SHOAL_GRANT, SHOAL_RUN_END, SHOAL_ABORT,
 *           SHOAL_ALIVE                                  (orchestrator -> all)
 *   base+1  SHOAL_JOIN, SHOAL_DONE, SHOAL_HEARTBEAT      (all -> orchestrator)
 *   base+2+(FNV-1a-64(whole channel name) mod 127)       every other channel
 *
 * In single-URL mode (`--lcm-url`) every channel is on that one URL instead. */
#ifndef SHOAL_RUNTIME_PORTS_H
#define SHOAL_RUNTIME_PORTS_H

#include "shoal/world/fnv1a.h"

#define SHOAL_HASHED_PORTS 127
#define SHOAL_PORT_BLOCK (2 + SHOAL_HASHED_PORTS) /* ports base .. base+128 */

/* True when channel[0..n) is the NUL-terminated `name`. */
SHOAL_INLINE int shoal_channel_is(const char* channel, size_t n, const char* name) {
  size_t i = 0;
  for (; i < n && name[i] != '\0'; ++i) {
    if (channel[i] != name[i]) return 0;
  }
  return i == n && name[i] == '\0';
}

/* Port offset from the base port of channel[0..n). */
SHOAL_INLINE int shoal_port_offset(const char* channel, size_t n) {
  if (shoal_channel_is(channel, n, "SHOAL_GRANT") || shoal_channel_is(channel, n, "SHOAL_RUN_END") ||
      shoal_channel_is(channel, n, "SHOAL_ABORT") || shoal_channel_is(channel, n, "SHOAL_ALIVE")) {
    return 0;
  }
  if (shoal_channel_is(channel, n, "SHOAL_JOIN") || shoal_channel_is(channel, n, "SHOAL_DONE") ||
      shoal_channel_is(channel, n, "SHOAL_HEARTBEAT")) {
    return 1;
  }
  return 2 + (int)(shoal_fnv1a64(channel, n) % SHOAL_HASHED_PORTS);
}

#endif /* SHOAL_RUNTIME_PORTS_H */
