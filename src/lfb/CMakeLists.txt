target_sources(deepimage_lib PRIVATE Lfb.cpp LfbBase.cpp PrefixSum.cpp BruteForceLfb.cpp
                                     LinkedListLfb.cpp LinkedPagesLfb.cpp LinearizedLfb.cpp
                                     CoalescedLfb.cpp LayoutMemory.cpp)
