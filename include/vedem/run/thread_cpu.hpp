// vedem run: the CPU time of the calling thread [s] (CLOCK_THREAD_CPUTIME_ID), a work item's cost
// without the other jobs on the machine (threads a library starts for itself are not counted).
#pragma once

namespace vedem {

double thread_cpu_s();

}  // namespace vedem
