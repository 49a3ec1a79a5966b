// slots.h: generation-checked id tables (worlds, trees, cloths).
#ifndef PENDULA_SLOTS_H
#define PENDULA_SLOTS_H

#include "core.h"

namespace pdl {

// Ids: low 16 bits index + 1, high 16 bits generation, bumped on release so stale ids miss.
struct Slot { void* ptr; uint16_t generation; int32_t next_free; };  // 16 bytes

struct SlotTable {
  static constexpr int32_t kLimit = 0xffff;  // live entries: indices fit the id's 16 bits
  Slot* slots = nullptr;
  int32_t count = 0, capacity = 0, free_head = -1;

  bool full() const { return free_head < 0 && count >= kLimit; }

  uint32_t insert(void* ptr) {
    int32_t index = free_head;
    if (index >= 0) {
      free_head = slots[index].next_free;
    } else {
      if (count == capacity) {
        int32_t cap = capacity ? capacity * 2 : 16;
        if (cap > kLimit) cap = kLimit;
        if (cap <= count) return 0;
        Slot* grown = static_cast<Slot*>(mem_alloc(sizeof(Slot) * size_t(cap)));
        if (!grown) return 0;
        if (slots) memcpy(grown, slots, sizeof(Slot) * size_t(count));
        mem_free(slots);
        slots = grown;
        capacity = cap;
      }
      index = count++;
      slots[index].generation = 1;
    }
    slots[index].ptr = ptr;
    slots[index].next_free = -1;
    return (uint32_t(slots[index].generation) << 16) | uint32_t(index + 1);
  }

  void* find(uint32_t id) const {
    const int32_t index = int32_t(id & 0xffff) - 1;
    if (index < 0 || index >= count) return nullptr;
    const Slot& s = slots[index];
    if (!s.ptr || s.generation != uint16_t(id >> 16)) return nullptr;
    return s.ptr;
  }

  void release(uint32_t id) {
    const int32_t index = int32_t(id & 0xffff) - 1;
    Slot& s = slots[index];
    s.ptr = nullptr;
    s.generation = uint16_t(s.generation + 1);
    if (s.generation == 0) s.generation = 1;  // keep ids of reused slots distinct from 0
    s.next_free = free_head;
    free_head = index;
  }
};

}  // namespace pdl

#endif  // PENDULA_SLOTS_H
