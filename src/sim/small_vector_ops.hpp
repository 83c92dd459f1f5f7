#pragma once
// The vector operations ARKODE spends most of a step in, for the ship's
// state of 2-4 numbers: N_VSerial's own arithmetic in its own order (the
// same digits), without its dispatch on special cases, which for so short a
// vector cost more than the sums (N_VLinearCombination_Serial alone was a
// quarter of a PID hour's instructions). SUNDIALS's vector interface is
// made to be replaced so; the rest of the operations stay N_VSerial's.
// Private to src/sim/ (and its test).
#include <sundials/sundials_nvector.h>

namespace nomoto::sundials {

int small_linear_combination(int nvec, double* c, N_Vector* X, N_Vector z);
void small_scale(double c, N_Vector x, N_Vector z);
double small_wrms_norm(N_Vector x, N_Vector w);
/// Gives the serial vector `v` (and every clone made of it after) these three.
void use_small_vector_ops(N_Vector v);

}  // namespace nomoto::sundials
