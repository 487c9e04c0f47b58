# Tests of demla::la: one file per source file of limit_analysis/src.
