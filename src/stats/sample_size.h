#pragma once

// How many test views a claim needs: sample sizes for telling two recognition rates apart.

#include <cstddef>

namespace evalrun {

// Test views per pipeline for a two-sided test at `confidence` (e.g. 0.95) to detect, with
// probability `power` (e.g. 0.8), a difference `delta` between two independent rates `rate`
// and `rate + delta` (Fleiss, Levin & Paik 2003, eq. 4.14, without continuity correction).
// `rate` and `rate + delta` must lie in [0, 1] (the caller clamps); `delta` != 0.
size_t ViewsToDetectUnpaired(double rate, double delta, double confidence, double power);

// The same for paired outcomes tested with McNemar's test (Connor 1987): `discordant` is the
// share of test cases the two pipelines disagree on (both wrong and right do not count), which
// must exceed |delta|. Paired designs need fewer views when the pipelines mostly agree.
size_t ViewsToDetectPaired(double discordant, double delta, double confidence, double power);

}  // namespace evalrun
