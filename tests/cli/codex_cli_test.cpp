// End-to-end tests of viaface codex (placeholder: filled in by issue 5).
#include <gtest/gtest.h>
