# Tests of demla::compare: one file per source file of compare/src.
