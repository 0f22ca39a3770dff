# frontend only for flite speech, whose phone times are the known answer of the accuracy test. The
# PocketSphinx model and the LibriVox utterances are Debian packages (pocketsphinx-en-us,
# pocketsphinx-testdata); *DataTest suites read the MOCHA-TIMIT sample of ../shared/data.
viaface_test_executable(acoustics acoustics frontend)
viaface_discover_tests(acoustics_test acoustics unit)
