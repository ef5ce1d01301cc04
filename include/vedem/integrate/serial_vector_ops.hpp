// vedem::use_compiled_serial_ops: gives a SUNDIALS serial N_Vector vedem's own loops for every
// vector operation CVODE calls (linear sums, scalings, weighted RMS norms, dot products, the fused
// and vector-array operations).
//
// Why: Debian's libsundials 6.4.1 is built without optimization (its N_VWSqrSumLocal_Serial keeps
// every operand on the stack), so on the 648,792-state seed 002 system N_VWrmsNorm_Serial took
// 11 ms per call and the weighted norms alone were 27 % of a CVODE point's CPU time (perf, 100 Hz).
// The same operations compiled with vedem take ~0.7 ms. Clones (CVODE clones its work vectors from
// the state vector) copy the operation table, so setting it on the state vector is enough.
//
// The element-wise operations do SUNDIALS' arithmetic (one exception: N_VLinearSum with a = +-b
// computes a x + b y, SUNDIALS a (x +- y): they differ in the last bit); the reductions (norms, dot
// products) add in four interleaved partial sums, so they differ from SUNDIALS' one running sum by
// round-off only; they are deterministic for a given length.
#pragma once

#include <nvector/nvector_serial.h>

namespace vedem::sundials {

// v must be a serial vector (N_VNew_Serial); its operation table is overwritten in place and the
// fused and vector-array operations are switched on.
void use_compiled_serial_ops(N_Vector v);

}  // namespace vedem::sundials
