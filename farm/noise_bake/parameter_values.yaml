parameterValues:
  - name: deadline:targetTaskRunStatus
    value: READY
  - name: deadline:maxFailedTasksCount
    value: 20
  - name: deadline:maxRetriesPerTask
    value: 3
  - name: deadline:priority
    value: 50
