// End-to-end tests of viaface say (placeholder: filled in by issue 5).
#include <gtest/gtest.h>
