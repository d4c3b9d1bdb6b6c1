<ServerManagerConfiguration>
  <!-- AWC Compare: error of a decoded series against its original, per
       point (for colouring) and per step (field data, for Plot Data Over
       Time). -->
  <ProxyGroup name="filters">
    <SourceProxy name="AWCCompareFilter"
                 class="vtkAWCCompareFilter"
                 label="AWC Compare">
      <Documentation
          short_help="Error of a decoded mesh against the original."
          long_help="Adds the per-point error magnitude and the step's RMSE, max and KG error of a decoded mesh against the original.">
        Compares a decoded mesh (for example an AWC Reader) with the
        original it was written from (same points in the same order).  The
        output is the decoded mesh with the point array ErrorMagnitude and
        the field arrays RMSE and MaxError (absolute) and KGError (percent),
        next to the reader's own AWC* field arrays.  Apply Plot Data Over
        Time (Field Data) to see the error against time.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>The original mesh series.</Documentation>
      </InputProperty>

      <InputProperty name="Decoded" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>The decoded mesh series (same points, same order).</Documentation>
      </InputProperty>

      <Hints>
        <ShowInMenu category="AWC"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
