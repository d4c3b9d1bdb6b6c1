<ServerManagerConfiguration>
  <!-- AWC Hierarchy Levels: shows, per point, the batch in which the codec's
       progressive hierarchy removes it.  It lets a user see what the codec
       will do with a mesh (and whether it refuses it) before compressing. -->
  <ProxyGroup name="filters">
    <SourceProxy name="AWCHierarchyFilter"
                 class="vtkAWCHierarchyFilter"
                 label="AWC Hierarchy Levels">
      <Documentation
          short_help="Colour a surface mesh by AWC hierarchy batch."
          long_help="Builds the AWC progressive hierarchy of a polygonal surface and stores, per point, the batch that removes it.">
        Builds the progressive hierarchy that the AWC codec uses for a
        polygonal surface mesh and adds the point array AWCBatch: the batch
        (level) in which each vertex is removed, 0 being removed first from
        the full mesh, and -1 for the vertices of the base mesh that are
        never removed.  AWCBatch is the output's active scalars, so the mesh
        is coloured by it on Apply.  The field arrays AWCNumBatches and
        AWCNumBase give the number of batches and of base vertices.  Meshes the codec refuses
        (for example with an edge shared by more than two triangles) produce
        an error naming the offending element.  Triangle strips are not
        accepted; apply Triangulate first.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <!-- The codec works on surface polygons only. -->
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>
          The polygonal surface (triangles, quads or other polygons).
        </Documentation>
      </InputProperty>

      <Hints>
        <ShowInMenu category="AWC"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
