// Every unit of the fixed-point datapath. See model/datapath/README.md for ports and sequencing.
#pragma once

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/composite.hpp"
#include "leapcast/dp/config.hpp"
#include "leapcast/dp/fixed.hpp"
#include "leapcast/dp/frame.hpp"
#include "leapcast/dp/gradient.hpp"
#include "leapcast/dp/interpolate.hpp"
#include "leapcast/dp/ray_setup.hpp"
#include "leapcast/dp/registers.hpp"
#include "leapcast/dp/shade.hpp"
#include "leapcast/dp/skip.hpp"
#include "leapcast/dp/trace.hpp"
