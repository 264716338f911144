/* memcpy and memset for the image: byte loops, 40-odd bytes of flash together, where newlib's
 * (memcpy-stub.o + memset.o, ~300 bytes) would not fit the 31 KB left beside the config page.
 * The firmware needs nothing else from a C library (scripts/check-firmware-cross.sh).  The
 * loops must not be turned back into calls to themselves: -fno-tree-loop-distribute-patterns
 * (GCC's loop-to-memcpy/memset pass) is off for these two functions; `used` keeps them
 * through link-time optimisation, which emits calls to them after it has dropped what
 * looked unreferenced. */
#include <stddef.h>
#include <string.h>

#define LM_MEM_FN __attribute__((used, optimize("no-tree-loop-distribute-patterns")))

LM_MEM_FN void *memcpy(void *restrict dst, const void *restrict src, size_t n)
{
    unsigned char *d = dst;
    const unsigned char *s = src;
    while (n-- != 0u) {
        *d++ = *s++;
    }
    return dst;
}

LM_MEM_FN void *memset(void *dst, int c, size_t n)
{
    unsigned char *d = dst;
    while (n-- != 0u) {
        *d++ = (unsigned char)c;
    }
    return dst;
}
