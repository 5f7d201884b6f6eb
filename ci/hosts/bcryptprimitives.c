/*
 * bcryptprimitives.c — TEST-ONLY stand-in for Windows' bcryptprimitives.dll inside a Wine prefix.
 * NEVER SHIPPED: ci/windows.sh builds it into the throw-away prefix under target/, ci/package.sh
 * does not touch it.
 *
 * Rust's std (>= 1.78) imports bcryptprimitives.dll!ProcessPrng on Windows for its random keys
 * (HashMap seeds). Windows 10 and later have it; Wine 8.0 does not, so a DLL importing it fails
 * to load under Wine (../shared/specs/windows-build.md, notes and risk 3). This stub exports
 * ProcessPrng and forwards to advapi32's SystemFunction036 (RtlGenRandom), the system random
 * source that older Rust versions used.
 */
#include <windows.h>

/* advapi32!SystemFunction036, better known as RtlGenRandom. */
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

/* BOOL ProcessPrng(PBYTE pbData, SIZE_T cbData): always succeeds on Windows (returns TRUE). */
__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x40000000u ? 0x40000000u : (ULONG)len;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
