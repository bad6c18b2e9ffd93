// adastab/identify/identify.hpp -- disturbance identification (thesis Sec. 3.1):
// batch AR fit with FPE order selection, companion realisation, the
// sliding-window identifier of Algorithm 3.1, multiple channels (Eq. (5.30))
// and the parametric models of Algorithm 3.2. See docs/identification.md.
#pragma once

#include "adastab/identify/ar_fit.hpp"
#include "adastab/identify/companion.hpp"
#include "adastab/identify/multi_channel.hpp"
#include "adastab/identify/parametric.hpp"
#include "adastab/identify/sliding_ar_identifier.hpp"
