// How the process's heap treats freed memory. No MPI.
#pragma once

namespace segdem {

// Keeps freed heap memory in the process instead of returning it to the kernel. A neighbour
// rebuild allocates and frees tens of megabytes of scratch (history records, search bins,
// lists) every few dozen steps; with glibc's defaults that memory went back to the kernel and
// every rebuild faulted it in again, zeroed, which on the 30k stream bench cost more than the
// pair search itself. The resident set then stays at its high-water mark, where a time-stepping
// run sits anyway. Blocks above 32 MB (glibc's largest heap threshold) are still mapped apart.
// Call once at start-up, after MPI_Init (an MPI library may set these thresholds itself) and
// before the first large allocation. No-op outside glibc.
void keep_freed_memory();

} // namespace segdem
