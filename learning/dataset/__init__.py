"""Plan collection in Drake: tool tables, the data set's records, labels and augmentation."""
